#pragma once
// Floor trajectories: each dancer's root (pelvis) position on the floor per frame, in metres, in
// Troupe's Z-up frame (the floor is x-y), for spreadsheets, plots and stage plans.
//
//   CSV   dancer,frame,time,x,y            one row per dancer and frame, time = frame / fps
//   JSON  {"fps", "units": "m", "up": "z", "frames", "dancers": [{"dancer", "x": [...], "y": [...]}]}
#include <string>

#include <torch/torch.h>

namespace troupe::exporting {

// `floor` is (C, T, >= 2): x, y (metres) of every dancer's root per frame, e.g. a motion's
// trans. Both write atomically and throw Error naming `path`.
void write_trajectories_csv(const std::string& path, const torch::Tensor& floor, double fps);
void write_trajectories_json(const std::string& path, const torch::Tensor& floor, double fps);

}  // namespace troupe::exporting
