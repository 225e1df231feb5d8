#!/usr/bin/python3
"""Reads Troupe's exports with code that shares nothing with Troupe's writers (Python, NumPy and
the formats' specifications) and checks them against the motion file they came from.

    check_exports.py FORMAT MOTION.npz EXPORT_DIR [NAME] [UNITS]

FORMAT is bvh, glb, smpl-pkl, amass-npz, smplx-npz or csv; NAME the files' base name (default "motion");
UNITS the BVH units, m or cm. Exits non-zero with a message on the first disagreement.
"""
import json
import pickle
import struct
import sys

import numpy as np

TOLERANCE_M = 1e-3  # joint positions must agree within 1 mm


def fail(message):
    sys.exit("check_exports: " + message)


def expect(condition, message):
    if not condition:
        fail(message)


def zup_to_yup(points):
    """Troupe works Z-up, (x, y, z)_zup = (x, -z, y)_yup, so y_up = (x, z, -y)."""
    return np.stack([points[..., 0], points[..., 2], -points[..., 1]], -1)


def axis_matrix(axis, degrees):
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    rows = {"X": [[one, zero, zero], [zero, c, -s], [zero, s, c]],
            "Y": [[c, zero, s], [zero, one, zero], [-s, zero, c]],
            "Z": [[c, -s, zero], [s, c, zero], [zero, zero, one]]}[axis]
    return np.moveaxis(np.array(rows), [0, 1], [-2, -1])


def compare_joints(found, expected, what):
    error = np.abs(found - expected).max()
    expect(error <= TOLERANCE_M, "%s: joints differ from the motion file's by %.3g m" % (what, error))


# ---- BVH --------------------------------------------------------------------------------------

def parse_bvh(text):
    tokens = text.split()
    pos = 0
    joints = []  # dicts: name, parent, offset, channels
    stack = []
    while tokens[pos] != "MOTION":
        token = tokens[pos]
        if token in ("ROOT", "JOINT"):
            joints.append({"name": tokens[pos + 1], "parent": stack[-1] if stack else -1, "channels": []})
            pos += 2
        elif token == "End":
            joints.append({"name": None, "parent": stack[-1], "channels": []})
            pos += 2
        elif token == "{":
            stack.append(len(joints) - 1)
            pos += 1
        elif token == "}":
            stack.pop()
            pos += 1
        elif token == "OFFSET":
            joints[stack[-1]]["offset"] = np.array([float(v) for v in tokens[pos + 1:pos + 4]])
            pos += 4
        elif token == "CHANNELS":
            n = int(tokens[pos + 1])
            joints[stack[-1]]["channels"] = tokens[pos + 2:pos + 2 + n]
            pos += 2 + n
        else:
            pos += 1  # HIERARCHY, Site
    expect(tokens[pos + 1] == "Frames:", "BVH: no Frames line")
    frames = int(tokens[pos + 2])
    expect(tokens[pos + 3:pos + 5] == ["Frame", "Time:"], "BVH: no Frame Time line")
    frame_time = float(tokens[pos + 5])
    values = np.array([float(v) for v in tokens[pos + 6:]])
    width = sum(len(j["channels"]) for j in joints)
    expect(values.size == frames * width, "BVH: %d motion values, expected %d" % (values.size, frames * width))
    return joints, frames, frame_time, values.reshape(frames, width)


def bvh_positions(joints, motion):
    """World positions (T, joints with names, 3) by forward kinematics from the BVH's own data."""
    frames = motion.shape[0]
    rotations, positions, column = [], [], 0
    for joint in joints:
        local = np.broadcast_to(np.eye(3), (frames, 3, 3))
        translation = np.broadcast_to(joint["offset"], (frames, 3)).copy()
        for channel in joint["channels"]:
            values = motion[:, column]
            column += 1
            if channel.endswith("position"):
                translation[:, "XYZ".index(channel[0])] += values
            else:
                local = local @ axis_matrix(channel[0], values)
        if joint["parent"] < 0:
            rotations.append(local)
            positions.append(translation)
        else:
            p = joint["parent"]
            positions.append(np.einsum("tij,tj->ti", rotations[p], translation) + positions[p])
            rotations.append(rotations[p] @ local)
    named = [i for i, j in enumerate(joints) if j["name"] is not None]
    return np.stack([positions[i] for i in named], 1)


def check_bvh(motion, out_dir, name, units):
    scale = {"m": 1.0, "cm": 100.0}[units]
    expected = zup_to_yup(motion["joints"])
    for c in range(expected.shape[0]):
        path = "%s/%s_dancer%d.bvh" % (out_dir, name, c)
        joints, frames, frame_time, values = parse_bvh(open(path).read())
        named = [j for j in joints if j["name"] is not None]
        expect(len(named) == 24, "%s: %d joints, expected 24" % (path, len(named)))
        expect(joints[0]["channels"] == ["Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation",
                                         "Xrotation"], "%s: root channels %s" % (path, joints[0]["channels"]))
        expect(frames == expected.shape[1], "%s: %d frames, expected %d" % (path, frames, expected.shape[1]))
        expect(abs(frame_time - 1.0 / float(motion["fps"])) < 1e-9, "%s: Frame Time %g" % (path, frame_time))
        # The BVH lists joints depth-first; match them to SMPL's order by the parent structure.
        order = bvh_joint_order(joints)
        compare_joints(bvh_positions(joints, values)[:, order] / scale, expected[c], path)


def bvh_joint_order(joints):
    """Index into the BVH's named joints of each SMPL joint, from the hierarchy's shape alone."""
    smpl_parents = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]
    named = [i for i, j in enumerate(joints) if j["name"] is not None]
    depth_first = []  # SMPL indices in depth-first order, children in index order

    def visit(j):
        depth_first.append(j)
        for child in [k for k, p in enumerate(smpl_parents) if p == j]:
            visit(child)
    visit(0)
    expect(len(named) == len(depth_first), "BVH: joint count")
    order = [0] * len(named)
    for bvh_index, smpl_index in enumerate(depth_first):
        order[smpl_index] = bvh_index
    return order


# ---- GLB --------------------------------------------------------------------------------------

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
DTYPES = {5126: np.float32, 5123: np.uint16, 5125: np.uint32, 5121: np.uint8}


def parse_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    expect(magic == b"glTF" and version == 2, "%s: not a glTF 2 binary" % path)
    expect(length == len(data), "%s: header length %d, file %d bytes" % (path, length, len(data)))
    json_length, json_type = struct.unpack_from("<I4s", data, 12)
    expect(json_type == b"JSON", "%s: first chunk is not JSON" % path)
    gltf = json.loads(data[20:20 + json_length])
    bin_start = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<I4s", data, bin_start)
    expect(bin_type == b"BIN\x00", "%s: second chunk is not BIN" % path)
    binary = data[bin_start + 8:bin_start + 8 + bin_length]

    def accessor(index):
        a = gltf["accessors"][index]
        view = gltf["bufferViews"][a["bufferView"]]
        width = COMPONENTS[a["type"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        values = np.frombuffer(binary, DTYPES[a["componentType"]], a["count"] * width, start)
        return values.reshape(a["count"], width) if width > 1 else values
    return gltf, accessor


def quaternion_matrices(q):
    """(..., 4) glTF quaternions (x, y, z, w) to rotation matrices."""
    x, y, z, w = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    rows = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return np.moveaxis(np.array(rows), [0, 1], [-2, -1])


def check_glb(motion, out_dir, name, units):
    path = "%s/%s.glb" % (out_dir, name)
    gltf, accessor = parse_glb(path)
    dancers, frames = motion["poses"].shape[:2]
    fps = float(motion["fps"])
    expect(len(gltf["skins"]) == dancers, "%s: %d skins for %d dancers" % (path, len(gltf["skins"]), dancers))
    expect(sum(len(s["joints"]) for s in gltf["skins"]) == 24 * dancers, "%s: skin joint count" % path)
    expect(len(gltf["animations"]) == 1, "%s: expected one animation" % path)
    animation = gltf["animations"][0]
    times = accessor(animation["samplers"][0]["input"])
    expect(times.size == frames, "%s: %d keys, expected %d" % (path, times.size, frames))
    expect(abs(times.max() - (frames - 1) / fps) < 1e-5, "%s: duration %g" % (path, times.max()))
    expect(all(s["interpolation"] == "LINEAR" for s in animation["samplers"]), "%s: interpolation" % path)

    nodes = gltf["nodes"]
    parent = {child: i for i, node in enumerate(nodes) for child in node.get("children", [])}
    tracks = {}
    for channel in animation["channels"]:
        sampler = animation["samplers"][channel["sampler"]]
        expect(accessor(sampler["input"]).size == frames, "%s: a channel's key count" % path)
        tracks[(channel["target"]["node"], channel["target"]["path"])] = accessor(sampler["output"]).astype(np.float64)

    expected = zup_to_yup(motion["joints"])
    for c, skin in enumerate(gltf["skins"]):
        joints = skin["joints"]
        expect(len(joints) == 24, "%s: skin %d has %d joints" % (path, c, len(joints)))
        expect(accessor(skin["inverseBindMatrices"]).shape == (24, 16), "%s: inverse bind matrices" % path)
        # Each skeleton hangs from its own untransformed scene root, named after the dancer.
        holder = parent.get(joints[0])
        expect(holder in gltf["scenes"][gltf.get("scene", 0)]["nodes"] and nodes[holder].get("name") == "dancer%d" % c
               and not {"translation", "rotation", "scale", "matrix"} & set(nodes[holder]),
               "%s: dancer %d's root joint is not under an untransformed scene root 'dancer%d'" % (path, c, c))
        world_rotation, world_position = {}, {}
        for j in joints:  # parents come first in the skin's order
            node = nodes[j]
            translation = tracks.get((j, "translation"), np.broadcast_to(node.get("translation", [0, 0, 0]), (frames, 3)))
            rotation = quaternion_matrices(tracks.get((j, "rotation"),
                                                      np.broadcast_to(node.get("rotation", [0, 0, 0, 1]), (frames, 4))))
            if j != joints[0]:
                p = parent[j]
                world_position[j] = np.einsum("tij,tj->ti", world_rotation[p], translation) + world_position[p]
                world_rotation[j] = world_rotation[p] @ rotation
            else:
                world_position[j], world_rotation[j] = translation, rotation
        compare_joints(np.stack([world_position[j] for j in joints], 1), expected[c], "%s dancer %d" % (path, c))

    for mesh in gltf["meshes"]:
        for primitive in mesh["primitives"]:
            weights = accessor(primitive["attributes"]["WEIGHTS_0"])
            positions = accessor(primitive["attributes"]["POSITION"])
            expect(len(weights) == len(positions), "%s: WEIGHTS_0 count" % path)
            expect(np.allclose(weights.sum(1), 1), "%s: weights do not sum to 1" % path)
            expect(accessor(primitive["attributes"]["JOINTS_0"]).max() < 24, "%s: joint index out of the skin" % path)
            expect(accessor(primitive["indices"]).max() < len(positions), "%s: index out of range" % path)


# ---- SMPL and trajectories ---------------------------------------------------------------------

def check_smpl_pkl(motion, out_dir, name, units):
    dancers, frames = motion["poses"].shape[:2]
    for c in range(dancers):
        path = "%s/%s_dancer%d.pkl" % (out_dir, name, c)
        with open(path, "rb") as f:
            d = pickle.load(f)
        expect(sorted(d) == ["smpl_poses", "smpl_scaling", "smpl_trans"], "%s: keys %s" % (path, sorted(d)))
        expect(d["smpl_poses"].shape == (frames, 72) and d["smpl_poses"].dtype == np.float32, "%s: smpl_poses" % path)
        expect(d["smpl_trans"].shape == (frames, 3) and d["smpl_trans"].dtype == np.float32, "%s: smpl_trans" % path)
        expect(np.allclose(d["smpl_scaling"], [1.0]), "%s: smpl_scaling" % path)
        # Y-up: the translation is the Z-up one with axes changed; the body joints are untouched.
        expect(np.allclose(d["smpl_trans"], zup_to_yup(motion["trans"][c]), atol=1e-6), "%s: trans not Y-up" % path)
        expect(np.allclose(d["smpl_poses"][:, 3:], motion["poses"][c][:, 3:], atol=1e-6), "%s: body poses" % path)


def check_amass_npz(motion, out_dir, name, units):
    dancers, frames = motion["poses"].shape[:2]
    for c in range(dancers):
        path = "%s/%s_dancer%d_amass.npz" % (out_dir, name, c)
        d = np.load(path)
        expect(sorted(d.files) == ["betas", "gender", "mocap_framerate", "poses", "trans"], "%s: %s" % (path, d.files))
        expect(d["poses"].shape == (frames, 156), "%s: poses %s" % (path, d["poses"].shape))
        expect(np.allclose(d["poses"][:, :66], motion["poses"][c][:, :66], atol=1e-6), "%s: body poses" % path)
        expect(not d["poses"][:, 66:].any(), "%s: hands not zero" % path)
        expect(np.allclose(d["trans"], motion["trans"][c], atol=1e-6), "%s: trans (Z-up)" % path)
        expect(d["betas"].shape == (16,) and not d["betas"].any(), "%s: betas" % path)
        expect(str(d["gender"]) == "neutral", "%s: gender %s" % (path, d["gender"]))
        expect(float(d["mocap_framerate"]) == float(motion["fps"]), "%s: mocap_framerate" % path)


def check_smplx_npz(motion, out_dir, name, units):
    """What the SMPL-X Blender add-on's Add Animation reads: trans, gender (as str()), the frame
    rate (as int()), betas and poses, one row of 55 joints (SMPL-X's order) per frame."""
    dancers, frames = motion["poses"].shape[:2]
    for c in range(dancers):
        path = "%s/%s_dancer%d_smplx.npz" % (out_dir, name, c)
        d = np.load(path)
        expect(sorted(d.files) == ["betas", "gender", "mocap_frame_rate", "poses", "trans"], "%s: %s" % (path, d.files))
        expect(d["poses"].shape == (frames, 165) and d["poses"].dtype == np.float64, "%s: poses %s %s"
               % (path, d["poses"].shape, d["poses"].dtype))
        expect(np.allclose(d["poses"][:, :66], motion["poses"][c][:, :66], atol=1e-6), "%s: body poses" % path)
        expect(not d["poses"][:, 66:].any(), "%s: jaw, eyes and fingers not zero" % path)
        expect(d["trans"].shape == (frames, 3) and d["trans"].dtype == np.float64, "%s: trans" % path)
        expect(np.allclose(d["trans"], motion["trans"][c], atol=1e-6), "%s: trans (Z-up)" % path)
        expect(d["betas"].shape == (10,) and d["betas"].dtype == np.float64 and not d["betas"].any(), "%s: betas" % path)
        expect(d["gender"].dtype.kind == "U" and str(d["gender"]) == "neutral", "%s: gender %s" % (path, d["gender"]))
        expect(d["mocap_frame_rate"].shape == () and int(d["mocap_frame_rate"]) == int(motion["fps"]),
               "%s: mocap_frame_rate" % path)


def check_csv(motion, out_dir, name, units):
    dancers, frames = motion["poses"].shape[:2]
    path = "%s/%s_trajectories.csv" % (out_dir, name)
    lines = open(path).read().splitlines()
    expect(lines[0] == "dancer,frame,time,x,y", "%s: header %s" % (path, lines[0]))
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    expect(rows.shape == (dancers * frames, 5), "%s: %s rows" % (path, rows.shape))
    expect(np.allclose(rows[:, 3:5], motion["trans"][..., :2].reshape(-1, 2), atol=1e-5), "%s: x, y" % path)
    expect(np.allclose(rows[:, 2], rows[:, 1] / float(motion["fps"]), atol=1e-6), "%s: time" % path)
    doc = json.load(open("%s/%s_trajectories.json" % (out_dir, name)))
    expect(len(doc["dancers"]) == dancers and doc["units"] == "m" and doc["up"] == "z", "trajectories.json")
    expect(np.allclose(doc["dancers"][-1]["y"], motion["trans"][-1, :, 1], atol=1e-6), "trajectories.json: y")


def main():
    fmt, motion_path, out_dir = sys.argv[1:4]
    name = sys.argv[4] if len(sys.argv) > 4 else "motion"
    units = sys.argv[5] if len(sys.argv) > 5 else "m"
    motion = np.load(motion_path)
    expect(str(motion["up"]) == "z", "%s: up is %s" % (motion_path, motion["up"]))
    checks = {"bvh": check_bvh, "glb": check_glb, "smpl-pkl": check_smpl_pkl, "amass-npz": check_amass_npz,
              "smplx-npz": check_smplx_npz, "csv": check_csv}
    checks[fmt]({k: motion[k].astype(np.float64) if k != "up" else motion[k] for k in motion.files}, out_dir, name,
                units)


if __name__ == "__main__":
    main()
