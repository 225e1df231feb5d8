"""Opens Troupe's exports in Blender, with Blender's own importers, and checks them against the
motion file they came from: one armature per dancer, and every dancer's bones, at every third
frame and the last, where motion.npz's joints are (within 1 cm). Run by blender_test.py as

    blender -b NAME.blend --factory-startup --python-exit-code 1 --python check_in_blender.py -- \
        EXPORT_DIR NAME MIXAMO_FBX MUSIC.wav TROUPE_BLENDER_DIR

EXPORT_DIR holds `troupe export --to all` of NAME (NAME.npz, .glb, _dancer<c>.bvh, .fbx, .blend);
MIXAMO_FBX is an FBX exported with --names mixamo. The .blend is Blender's startup file here, so
it is checked as it opens. Exits non-zero with a message on the first disagreement.
"""
import os
import sys
import wave

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

TOLERANCE_M = 0.01
SMPL_JOINTS = [
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2", "left_ankle", "right_ankle",
    "spine3", "left_foot", "right_foot", "neck", "left_collar", "right_collar", "head", "left_shoulder",
    "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hand", "right_hand"]
MIXAMO_JOINTS = [  # Mixamo's names for SMPL's joints, in SMPL's order
    "Hips", "LeftUpLeg", "RightUpLeg", "Spine", "LeftLeg", "RightLeg", "Spine1", "LeftFoot", "RightFoot", "Spine2",
    "LeftToeBase", "RightToeBase", "Neck", "LeftShoulder", "RightShoulder", "Head", "LeftArm", "RightArm",
    "LeftForeArm", "RightForeArm", "LeftHand", "RightHand", "LeftHandIndex1", "RightHandIndex1"]


def expect(condition, message):
    if not condition:
        print("check_in_blender: " + message, flush=True)
        sys.exit(1)


def armatures():
    found = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    return sorted(found, key=lambda o: o.name)


def sampled_frames(frames):
    return sorted(set(range(0, frames, 3)) | {frames - 1})


def compare_bones(what, armature, bone_names, expected, first_frame):
    """expected: (T, 24, 3) Z-up joints; motion frame t is Blender frame first_frame + t."""
    scene = bpy.context.scene
    for name in bone_names:
        expect(name in armature.pose.bones, "%s: %s has no bone %s" % (what, armature.name, name))
    error = 0.0
    for t in sampled_frames(expected.shape[0]):
        scene.frame_set(first_frame + t)
        for j, name in enumerate(bone_names):
            found = armature.matrix_world @ armature.pose.bones[name].head
            error = max(error, float(np.abs(np.array(found) - expected[t, j]).max()))
    expect(error <= TOLERANCE_M, "%s: %s's bones are up to %.4f m from motion.npz's joints" % (what, armature.name, error))
    print("%s: %s within %.2g m" % (what, armature.name, error))


def check_blend(motion, music):
    scene = bpy.context.scene
    joints, fps = motion["joints"], float(motion["fps"])
    dancers, frames = joints.shape[:2]
    found = armatures()
    expect([a.name for a in found] == sorted("dancer%d" % c for c in range(dancers)),
           ".blend: armatures %s, expected one per dancer" % [a.name for a in found])
    actions = {a.animation_data.action.name for a in found if a.animation_data and a.animation_data.action}
    expect(len(actions) == dancers == len(bpy.data.actions), ".blend: %d actions for %d dancers" % (len(actions), dancers))
    for action in bpy.data.actions:
        first, last = action.frame_range
        expect(first <= 1 and last >= frames, ".blend: action %s covers frames %g-%g, not 1-%d" % (action.name, first, last, frames))
    expect(abs(scene.render.fps / scene.render.fps_base - fps) < 1e-6, ".blend: scene at %g fps" % scene.render.fps)
    expect((scene.frame_start, scene.frame_end) == (1, frames), ".blend: frame range %d-%d" % (scene.frame_start, scene.frame_end))
    editor = scene.sequence_editor
    every_strip = [] if not editor else editor.strips_all if hasattr(editor, "strips_all") else editor.sequences_all
    strips = [s for s in every_strip if s.type == "SOUND"]
    with wave.open(music) as w:
        music_frames = w.getnframes() / w.getframerate() * fps
    expect(len(strips) == 1 and strips[0].frame_start == 1 and abs(strips[0].frame_final_duration - music_frames) <= 1
           and strips[0].sound.packed_file is not None,
           ".blend: expected one packed sound strip from frame 1 lasting %.1f frames" % music_frames)
    colours = set()
    for armature in found:
        bodies = [o for o in armature.children if o.type == "MESH"]
        expect(len(bodies) == 1 and bodies[0].active_material, ".blend: %s has no coloured body" % armature.name)
        colours.add(tuple(round(v, 4) for v in bodies[0].active_material.diffuse_color))
        compare_bones(".blend", armature, SMPL_JOINTS, joints[int(armature.name[len("dancer"):])], 1)
    expect(len(colours) == dancers, ".blend: dancers share colours")
    expect("floor" in scene.objects, ".blend: no floor")
    expect(scene.camera is not None, ".blend: no camera")
    for t in sampled_frames(frames):  # every joint of every dancer in the camera's view
        for point in joints[:, t].reshape(-1, 3):
            x, y, depth = world_to_camera_view(scene, scene.camera, Vector(point))
            expect(0 <= x <= 1 and 0 <= y <= 1 and depth > 0, ".blend: a joint at frame %d is out of the camera's view" % t)


def fresh_scene(fps, troupe_blender):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    troupe_blender.make_importers_work()
    bpy.context.scene.render.fps = round(fps)
    bpy.context.scene.render.fps_base = round(fps) / fps


def check_glb(path, motion):
    bpy.ops.import_scene.gltf(filepath=path)
    found = armatures()
    dancers = motion["joints"].shape[0]
    expect([a.name for a in found] == sorted("dancer%d" % c for c in range(dancers)),
           "GLB: armatures %s, expected one per dancer" % [a.name for a in found])
    for c, armature in enumerate(sorted(found, key=lambda a: int(a.name[len("dancer"):]))):
        compare_bones("GLB", armature, ["dancer%d_%s" % (c, j) for j in SMPL_JOINTS], motion["joints"][c], 0)


def check_bvh(paths, motion):
    for c, path in enumerate(paths):
        bpy.ops.import_anim.bvh(filepath=path, frame_start=1)
        armature = bpy.context.view_layer.objects.active
        expect(armature.type == "ARMATURE", "%s: no armature" % path)
        compare_bones(os.path.basename(path), armature, SMPL_JOINTS, motion["joints"][c], 1)
    expect(len(armatures()) == len(paths), "BVH: %d armatures for %d files" % (len(armatures()), len(paths)))


def check_fbx(path, motion, bone_names):
    bpy.ops.import_scene.fbx(filepath=path)
    found = armatures()
    dancers = motion["joints"].shape[0]
    expect([a.name for a in found] == sorted("dancer%d" % c for c in range(dancers)),
           "%s: armatures %s, expected one per dancer" % (path, [a.name for a in found]))
    for armature in found:
        # Metres declared as the file's unit: the armatures come back at scale 1, as Unity shows them.
        expect(np.allclose(armature.matrix_world.to_scale(), 1, atol=1e-4), "%s: %s imports at scale %s"
               % (path, armature.name, tuple(armature.matrix_world.to_scale())))
        what = os.path.join(os.path.basename(os.path.dirname(path)), os.path.basename(path))  # export/ or mixamo/
        compare_bones(what, armature, bone_names, motion["joints"][int(armature.name[len("dancer"):])], 1)


def main():
    export_dir, name, mixamo_fbx, music, troupe_blender_dir = sys.argv[sys.argv.index("--") + 1:]
    sys.path.insert(0, troupe_blender_dir)
    import troupe_blender
    motion = np.load(os.path.join(export_dir, name + ".npz"))
    motion = {"joints": motion["joints"].astype(np.float64), "fps": float(motion["fps"])}
    dancers = motion["joints"].shape[0]
    check_blend(motion, music)
    fresh_scene(motion["fps"], troupe_blender)
    check_glb(os.path.join(export_dir, name + ".glb"), motion)
    fresh_scene(motion["fps"], troupe_blender)
    check_bvh([os.path.join(export_dir, "%s_dancer%d.bvh" % (name, c)) for c in range(dancers)], motion)
    fresh_scene(motion["fps"], troupe_blender)
    check_fbx(os.path.join(export_dir, name + ".fbx"), motion, SMPL_JOINTS)
    fresh_scene(motion["fps"], troupe_blender)
    check_fbx(mixamo_fbx, motion, MIXAMO_JOINTS)
    print("check_in_blender: all good")


main()
