#include "data/prepare.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "audio/decode.h"
#include "audio/slice.h"
#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/error.h"
#include "core/parallel.h"
#include "data/aioz.h"
#include "motion/representation.h"

namespace troupe::data {

namespace fs = std::filesystem;

std::vector<int64_t> window_starts(int64_t motion_frames, size_t audio_windows, const CacheOptions& options) {
  if (options.window < 1 || options.stride < 1) throw Error("window and stride must be at least one frame");
  std::vector<int64_t> starts;
  for (int64_t k = 0; k < static_cast<int64_t>(audio_windows); ++k) {
    const int64_t start = k * options.stride;
    if (start + options.window > motion_frames) break;
    starts.push_back(start);
  }
  return starts;
}

std::vector<float> window_music_features(const audio::Audio& slice, const CacheOptions& options,
                                         const std::string& source) {
  audio::Matrix features = audio::slice_features(slice, options.features);
  if (options.features == audio::FeatureSet::kBailando438) features = audio::pack_pairs(features);
  if (static_cast<int64_t>(features.rows) < options.window) {
    throw Error(source + ": a window's music gives " + std::to_string(features.rows) + " feature frames, fewer than " +
                std::to_string(options.window));
  }
  return {features.data.begin(), features.data.begin() + static_cast<std::ptrdiff_t>(options.window * features.cols)};
}

torch::Tensor pad_dancers(const torch::Tensor& tensor, int64_t count, int64_t dancer_dim) {
  const int64_t missing = count - tensor.size(dancer_dim);
  if (missing <= 0) return tensor;
  auto shape = tensor.sizes().vec();
  shape[static_cast<size_t>(dancer_dim)] = missing;
  return torch::cat({tensor, tensor.narrow(dancer_dim, 0, 1).expand(shape)}, dancer_dim);
}

namespace {

double window_seconds(const CacheOptions& o) { return static_cast<double>(o.window) / kAiozFps; }
double stride_seconds(const CacheOptions& o) { return static_cast<double>(o.stride) / kAiozFps; }

void add_options(Fnv1a64& hash, const CacheOptions& options) {
  hash.add(int64_t{kCacheFormatVersion}).add(options.window).add(options.stride);
  hash.add(static_cast<int64_t>(options.features));
  for (const int64_t count : options.dancer_counts) hash.add(count);
  hash.add(options.pad_to);
}

void add_file_stamp(Fnv1a64& hash, const std::string& path) {
  std::error_code ec;
  const auto size = path.empty() ? 0 : fs::file_size(path, ec);
  const auto time = path.empty() || ec ? fs::file_time_type{} : fs::last_write_time(path, ec);
  hash.add(path).add(static_cast<int64_t>(ec ? 0 : size)).add(static_cast<int64_t>(time.time_since_epoch().count()));
}

// Identifies one sequence's prepared part: its files as they are now, under these options.
uint64_t sequence_stamp(const SequenceFiles& files, const CacheOptions& options) {
  Fnv1a64 hash;
  add_options(hash, options);
  hash.add(files.name).add(files.split);
  add_file_stamp(hash, files.motion_path);
  add_file_stamp(hash, files.music_path);
  return hash.value();
}

// One sequence's windows, ready to be appended to its split's files.
struct SequencePart {
  int64_t dancers = 0, frames = 0;
  int64_t real_dancers = 0;  // the first real_dancers of `dancers` are real, the rest padding
  std::vector<int64_t> starts;
  std::vector<float> motion;  // (dancers, frames, 151)
  std::vector<float> music;   // (windows, L, music_dim)
};

std::vector<float> to_floats(const torch::Tensor& tensor) {
  const auto contiguous = tensor.to(torch::kFloat32).contiguous();
  const float* data = contiguous.data_ptr<float>();
  return {data, data + contiguous.numel()};
}

void check_lengths(const audio::Audio& music, int64_t frames, const SequenceFiles& files) {
  const double music_seconds = static_cast<double>(music.samples.size()) / music.sample_rate;
  const double motion_seconds = static_cast<double>(frames) / kAiozFps;
  if (std::abs(music_seconds - motion_seconds) > kMaxMusicMotionMismatchSeconds) {
    fail_file(files.music_path, "music lasts " + std::to_string(music_seconds) + " s but the motion (" +
                                    std::to_string(frames) + " frames) lasts " + std::to_string(motion_seconds) +
                                    " s; they must match within " + std::to_string(kMaxMusicMotionMismatchSeconds) + " s");
  }
}

SequencePart make_part(const GroupSequence& sequence, const SequenceFiles& files, const CacheOptions& options) {
  if (files.music_path.empty()) fail_file(files.motion_path, "no music file for sequence " + files.name);
  const audio::Audio music = audio::decode_file(files.music_path);
  check_lengths(music, sequence.frames(), files);
  SequencePart part;
  part.real_dancers = sequence.dancers();
  part.dancers = std::max(part.real_dancers, options.pad_to);
  part.starts = window_starts(sequence.frames(),
                              audio::slice_count(music, window_seconds(options), stride_seconds(options)), options);
  if (part.starts.empty()) return part;
  part.frames = part.starts.back() + options.window;
  const motion::SmplMotion kept{sequence.motion.poses.narrow(1, 0, part.frames),
                                sequence.motion.trans.narrow(1, 0, part.frames)};
  part.motion = to_floats(pad_dancers(motion::encode_motion(kept), options.pad_to));
  for (size_t k = 0; k < part.starts.size(); ++k) {
    const audio::Audio slice = audio::slice_window(music, k, window_seconds(options), stride_seconds(options));
    const std::vector<float> features = window_music_features(slice, options, files.music_path);
    part.music.insert(part.music.end(), features.begin(), features.end());
  }
  return part;
}

// Part files: magic, stamp, sizes, starts, motion, music; all native-endian, read only by the
// machine that wrote them.
constexpr char kPartMagic[8] = {'T', 'R', 'P', 'A', 'R', 'T', '2', '\0'};
constexpr size_t kPartHeader = 6;  // stamp, dancers, real dancers, frames, windows, music floats

template <typename T>
void write_raw(std::ostream& out, const T* data, size_t count) {
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
}

void write_part(const std::string& path, uint64_t stamp, const SequencePart& part) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(kPartMagic, sizeof kPartMagic);
    const int64_t header[kPartHeader] = {static_cast<int64_t>(stamp),           part.dancers, part.real_dancers,
                                         part.frames, static_cast<int64_t>(part.starts.size()),
                                         static_cast<int64_t>(part.music.size())};
    write_raw(out, header, kPartHeader);
    write_raw(out, part.starts.data(), part.starts.size());
    write_raw(out, part.motion.data(), part.motion.size());
    write_raw(out, part.music.data(), part.music.size());
  });
}

template <typename T>
bool read_raw(std::istream& in, T* data, size_t count) {
  in.read(reinterpret_cast<char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
  return static_cast<bool>(in);
}

// The part at `path` if it exists, is whole and carries `stamp`.
std::optional<SequencePart> read_part(const std::string& path, uint64_t stamp) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  char magic[sizeof kPartMagic];
  int64_t header[kPartHeader];
  if (!read_raw(in, magic, sizeof magic) || std::memcmp(magic, kPartMagic, sizeof magic) != 0 ||
      !read_raw(in, header, kPartHeader) || static_cast<uint64_t>(header[0]) != stamp) {
    return std::nullopt;
  }
  SequencePart part;
  part.dancers = header[1];
  part.real_dancers = header[2];
  part.frames = header[3];
  part.starts.resize(static_cast<size_t>(header[4]));
  part.motion.resize(static_cast<size_t>(part.dancers * part.frames * motion::kFrameDim));
  part.music.resize(static_cast<size_t>(header[5]));
  if (!read_raw(in, part.starts.data(), part.starts.size()) || !read_raw(in, part.motion.data(), part.motion.size()) ||
      !read_raw(in, part.music.data(), part.music.size())) {
    return std::nullopt;
  }
  return part;
}

bool keeps_dancer_count(const CacheOptions& options, int64_t dancers) {
  return options.dancer_counts.empty() ||
         std::find(options.dancer_counts.begin(), options.dancer_counts.end(), dancers) != options.dancer_counts.end();
}

// kFiltered: a dancer count --dancers leaves out; kTooManyDancers: more than pad_to (reported
// with the reason); kSkipped: a bad sequence.
enum class Outcome { kKept, kResumed, kFiltered, kTooManyDancers, kSkipped };

bool is_kept(Outcome outcome) { return outcome == Outcome::kKept || outcome == Outcome::kResumed; }

struct WorkItem {
  const SequenceFiles* files = nullptr;
  std::string part_path;
  uint64_t stamp = 0;
  Outcome outcome = Outcome::kKept;
  std::string error;
};

void process(WorkItem& item, const PrepareOptions& options) {
  if (read_part(item.part_path, item.stamp)) {
    item.outcome = Outcome::kResumed;
    return;
  }
  const GroupSequence sequence = read_sequence(item.files->motion_path, item.files->name);
  if (!keeps_dancer_count(options.cache, sequence.dancers())) {
    item.outcome = Outcome::kFiltered;
    return;
  }
  if (options.cache.pad_to > 0 && sequence.dancers() > options.cache.pad_to) {
    item.outcome = Outcome::kTooManyDancers;
    item.error = std::to_string(sequence.dancers()) + " dancers, more than the " +
                 std::to_string(options.cache.pad_to) + " it is padded to (--pad-to)";
    return;
  }
  write_part(item.part_path, item.stamp, make_part(sequence, *item.files, options.cache));
}

// Runs every item on `threads` workers, recording each item's error instead of stopping.
// libtorch's own pool is held at one thread meanwhile: workers that each started a full OpenMP
// team would oversubscribe the cores.
void run_all(std::vector<WorkItem>& items, const PrepareOptions& options) {
  const int torch_threads = torch::get_num_threads();
  torch::set_num_threads(1);
  parallel_for_each(
      items.size(), options.threads,
      [&](size_t i) {
        try {
          process(items[i], options);
        } catch (const std::exception& e) {
          items[i].outcome = Outcome::kSkipped;
          items[i].error = e.what();
        }
      },
      options.progress);
  torch::set_num_threads(torch_threads);
}

std::string training_split(const std::vector<WorkItem>& items) {
  for (const char* name : {"train", "all"}) {
    for (const auto& item : items) {
      if (item.files->split == name && is_kept(item.outcome)) return name;
    }
  }
  throw Error("no sequence in a train split (or, without split lists, in the dataset) to fit the normalizer on");
}

// Streams one split's parts into its two files, filling in the manifest's table.
CachedSplit write_split(const std::string& split, const std::vector<WorkItem>& items, const std::string& out_dir) {
  CachedSplit table;
  Fnv1a64 motion_hash, music_hash;
  std::ofstream motion_out, music_out;
  const std::string motion_path = (fs::path(out_dir) / motion_file_name(split)).string();
  const std::string music_path = (fs::path(out_dir) / music_file_name(split)).string();
  motion_out.open(motion_path, std::ios::binary | std::ios::trunc);
  music_out.open(music_path, std::ios::binary | std::ios::trunc);
  if (!motion_out || !music_out) fail_file(out_dir, "cannot write the cache files");
  for (const auto& item : items) {
    if (item.files->split != split || !is_kept(item.outcome)) continue;
    const auto part = read_part(item.part_path, item.stamp);
    if (!part) fail_file(item.part_path, "prepared part vanished or changed while the cache was assembled");
    if (part->starts.empty()) continue;
    std::vector<bool> present(static_cast<size_t>(part->dancers), false);
    std::fill_n(present.begin(), part->real_dancers, true);
    table.sequences.push_back({item.files->name, part->dancers, std::move(present), part->frames, table.motion_floats,
                               part->starts, table.windows});
    write_raw(motion_out, part->motion.data(), part->motion.size());
    write_raw(music_out, part->music.data(), part->music.size());
    motion_hash.add(part->motion.data(), part->motion.size() * sizeof(float));
    music_hash.add(part->music.data(), part->music.size() * sizeof(float));
    table.motion_floats += static_cast<int64_t>(part->motion.size());
    table.music_floats += static_cast<int64_t>(part->music.size());
    table.windows += static_cast<int64_t>(part->starts.size());
  }
  motion_out.flush();
  music_out.flush();
  if (!motion_out || !music_out) fail_file(out_dir, "write failed (disk full?)");
  table.motion_checksum = motion_hash.hex();
  table.music_checksum = music_hash.hex();
  return table;
}

motion::Normalizer fit_normalizer(const std::string& split, const std::vector<WorkItem>& items) {
  motion::MinMaxStats stats;
  for (const auto& item : items) {
    if (item.files->split != split || !is_kept(item.outcome)) continue;
    auto part = read_part(item.part_path, item.stamp);
    if (!part || part->starts.empty()) continue;
    // The real dancers' rows only (they come first); padding copies them anyway.
    stats.add(torch::from_blob(part->motion.data(), {part->real_dancers * part->frames, motion::kFrameDim},
                               torch::kFloat32)
                  .to(torch::kFloat64));
  }
  if (stats.empty()) throw Error("the " + split + " split has no window long enough to fit the normalizer on");
  return motion::Normalizer(stats);
}

bool is_cache(const std::string& dir) { return fs::is_regular_file(fs::path(dir) / "manifest.json"); }

std::optional<std::string> existing_fingerprint(const std::string& cache_dir) {
  if (!is_cache(cache_dir)) return std::nullopt;
  std::ifstream in(fs::path(cache_dir) / "manifest.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return parse_manifest(text, cache_dir).fingerprint;
  } catch (const Error&) {
    return std::nullopt;  // another version or damaged: rebuilt
  }
}

// Moves the finished directory into place, replacing an old cache.
void publish(const std::string& finished, const std::string& cache_dir) {
  const std::string old = cache_dir + ".old";
  fs::remove_all(old);
  if (fs::exists(cache_dir)) fs::rename(cache_dir, old);
  fs::rename(finished, cache_dir);
  fs::remove_all(old);
}

}  // namespace

std::string dataset_fingerprint(const std::string& root, const CacheOptions& options) {
  const DatasetLayout layout = scan_dataset(root);
  Fnv1a64 hash;
  add_options(hash, options);
  for (const auto& files : layout.sequences) hash.add(static_cast<int64_t>(sequence_stamp(files, options)));
  return hash.hex();
}

PrepareReport prepare_dataset(const std::string& root, const std::string& cache_dir, const PrepareOptions& options) {
  options.cache.validate();
  const DatasetLayout layout = scan_dataset(root);
  const std::string fingerprint = dataset_fingerprint(root, options.cache);
  PrepareReport report;
  report.warnings = layout.warnings;
  if (existing_fingerprint(cache_dir) == fingerprint) {
    report.up_to_date = true;
    return report;
  }
  if (fs::exists(cache_dir) && !is_cache(cache_dir)) {
    fail_file(cache_dir, "exists and is not a Troupe dataset cache; refusing to replace it");
  }
  if (layout.sequences.empty()) fail_file(layout.motion_dir, "holds no .pkl motion files");

  const std::string partial = cache_dir + ".partial";
  fs::create_directories(fs::path(partial) / "parts");
  std::vector<WorkItem> items;
  for (const auto& files : layout.sequences) {
    WorkItem item;
    item.files = &files;
    item.part_path = (fs::path(partial) / "parts" / (files.name + ".part")).string();
    item.stamp = sequence_stamp(files, options.cache);
    items.push_back(item);
  }
  run_all(items, options);

  CacheManifest manifest;
  manifest.options = options.cache;
  manifest.source_root = fs::absolute(root).string();
  manifest.fingerprint = fingerprint;
  for (const auto& item : items) {
    if (item.outcome == Outcome::kSkipped) {
      if (!options.skip_bad) throw Error(item.error);
      manifest.skipped.emplace_back(item.files->name, item.error);
    }
    if (item.outcome == Outcome::kTooManyDancers) manifest.skipped.emplace_back(item.files->name, item.error);
    report.filtered += item.outcome == Outcome::kFiltered;
    report.resumed += item.outcome == Outcome::kResumed;
    report.sequences += is_kept(item.outcome);
  }

  const std::string out_dir = (fs::path(partial) / "cache").string();
  fs::remove_all(out_dir);
  fs::create_directories(out_dir);
  fit_normalizer(training_split(items), items).save((fs::path(out_dir) / "normalizer.pt").string());
  for (const auto& item : items) {
    if (!manifest.splits.count(item.files->split)) manifest.splits[item.files->split] = write_split(item.files->split, items, out_dir);
  }
  for (const auto& [split, table] : manifest.splits) report.windows[split] = table.windows;
  write_file_atomically((fs::path(out_dir) / "manifest.json").string(),
                        [&](std::ostream& out) { out << manifest_json(manifest); });
  publish(out_dir, cache_dir);
  fs::remove_all(partial);
  report.skipped = manifest.skipped;
  return report;
}

}  // namespace troupe::data
