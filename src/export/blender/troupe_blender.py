"""Troupe's Blender side: turns the GLB that `troupe export` writes into a scene ready to play
(one armature and capsule body per dancer, the music, a floor, a camera) and saves it as .blend
and/or exports it through Blender's own FBX exporter. `troupe export` embeds this file and runs

    blender -b --factory-startup --python-exit-code 1 --python troupe_blender.py -- JOB.json

JOB.json: {"glb", "audio" ("" for none), "fps", "frames", "bone_names" ({SMPL joint name: name to
give its bone}), "bounds" ([[x, y, z] lowest, [x, y, z] highest] of every joint, Z-up metres),
"blend" and "fbx" (paths to write, "" for none)}. In the .blend, motion frame t is Blender frame
t + 1, where the music starts; in the FBX it is time t / fps.

Tests import it for make_importers_work().
"""
import json
import math
import sys

import bpy
import numpy as np
from mathutils import Vector

FLOOR_MARGIN_M = 1.5     # floor beyond the dancers' farthest reach, each side
CAMERA_MARGIN_M = 1.0    # room around the group in the camera's view
CAMERA_PITCH_DEG = 12.0  # looking down on the group a little, so the floor paths read
FLOOR_GREY = (0.18, 0.18, 0.2, 1.0)
WORLD_GREY = (0.05, 0.05, 0.06)


def fail(message):
    # troupe reads the last line that starts with "troupe_blender: " as the reason.
    print("troupe_blender: " + message, flush=True)
    sys.exit(1)


def make_importers_work():
    """Debian's Blender 3.4 runs on NumPy 1.24 and Python 3.11, newer than its add-ons expect: the
    glTF importer asks for np.bool (gone since NumPy 1.24) and the BVH importer opens files in mode
    'rU' (refused since Python 3.11). Puts back what is missing; newer Blenders need neither, and
    the changes do nothing there."""
    if "bool" not in np.__dict__:
        np.bool = bool
    try:
        import io_anim_bvh.import_bvh as import_bvh
    except ImportError:  # an add-on layout this does not know: it has no 'rU' to work around
        return

    def open_without_universal_newlines(file, mode="r", *args, **kwargs):
        return open(file, mode.replace("U", ""), *args, **kwargs)
    import_bvh.open = open_without_universal_newlines


def action_fcurves(armature):
    """The curves of the armature's action: since Blender 4.4 they sit in the action's slot for
    the armature (5.0 drops action.fcurves)."""
    data = armature.animation_data
    try:
        from bpy_extras.anim_utils import action_get_channelbag_for_slot
    except ImportError:  # before 4.4
        return data.action.fcurves
    return action_get_channelbag_for_slot(data.action, data.action_slot).fcurves


def sequencer_strips(editor):
    """Blender 4.4 renamed the sequencer's "sequences" to "strips" (5.0 drops the old name)."""
    return editor.strips if hasattr(editor, "strips") else editor.sequences


def set_frame_rate(scene, fps):
    """Blender's rate is an integer over fps_base; 30 stays 30 / 1."""
    scene.render.fps = round(fps)
    scene.render.fps_base = round(fps) / fps


def dancer_armatures(scene):
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    return sorted(armatures, key=lambda o: int(o.name[len("dancer"):]))


def rename_bones(armature, bone_names):
    """The GLB's bones are dancer<c>_<SMPL joint>; within its own armature a dancer's bones take
    the plain names retargeting tools look for. Blender renames the action's channels with them."""
    prefix = armature.name + "_"
    for bone in armature.data.bones:
        bone.name = bone_names[bone.name[len(prefix):]]


def drop_stash(armature):
    """The glTF importer also puts a muted copy of each action on the NLA; the action is enough."""
    tracks = armature.animation_data.nla_tracks
    for track in list(tracks):
        tracks.remove(track)


def retime_keys(armature, scale, offset):
    """Moves every key of the armature's action from frame x to x * scale + offset."""
    for fcurve in action_fcurves(armature):
        points = np.empty(2 * len(fcurve.keyframe_points))
        fcurve.keyframe_points.foreach_get("co", points)
        points[0::2] = points[0::2] * scale + offset
        fcurve.keyframe_points.foreach_set("co", points)
        fcurve.update()


def import_dancers(job, scene):
    """The GLB's dancers, motion frame t keyed on frame t (the importer keys it at
    t * render.fps / fps, which differs when fps is not a whole number)."""
    bpy.ops.import_scene.gltf(filepath=job["glb"], bone_heuristic="FORTUNE")  # bones point at their child
    armatures = dancer_armatures(scene)
    if not armatures:
        fail(job["glb"] + ": Blender's glTF importer made no armature")
    for armature in armatures:
        rename_bones(armature, job["bone_names"])
        drop_stash(armature)
        retime_keys(armature, job["fps"] / scene.render.fps, 0)
    return armatures


def export_fbx(path):
    """Every frame baked (Blender's default range would stop at 250), no simplification, metres
    declared as the file's unit so Unity imports at scale 1 and Unreal converts to centimetres."""
    bpy.ops.export_scene.fbx(
        filepath=path, object_types={"ARMATURE", "MESH"}, apply_scale_options="FBX_SCALE_ALL",
        add_leaf_bones=False, bake_anim=True, bake_anim_use_all_bones=True, bake_anim_use_nla_strips=False,
        bake_anim_use_all_actions=False, bake_anim_force_startend_keying=True, bake_anim_step=1.0,
        bake_anim_simplify_factor=0.0)


def add_music(scene, path):
    editor = scene.sequence_editor_create()
    strip = sequencer_strips(editor).new_sound("music", path, 1, 1)  # channel 1, frame 1
    strip.sound.pack()  # inside the .blend, so it plays wherever the file goes
    scene.sync_mode = "AUDIO_SYNC"  # playback keeps to the music, dropping frames if it must


def add_floor(scene, low, high):
    size = max(high[0] - low[0], high[1] - low[1]) + 2 * FLOOR_MARGIN_M
    centre = ((low[0] + high[0]) / 2, (low[1] + high[1]) / 2, 0.0)
    bpy.ops.mesh.primitive_plane_add(size=size, location=centre)
    floor = bpy.context.object
    floor.name = "floor"
    material = bpy.data.materials.new("floor")
    material.diffuse_color = FLOOR_GREY
    material.use_nodes = True
    material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = FLOOR_GREY
    floor.data.materials.append(material)


def add_camera(scene, low, high):
    """In front of the group (dancers face -y), far enough that the whole box of their reach fits
    the frame across and up, tilted down by CAMERA_PITCH_DEG."""
    data = bpy.data.cameras.new("camera")
    camera = bpy.data.objects.new("camera", data)
    scene.collection.objects.link(camera)
    render = scene.render
    aspect = render.resolution_x / render.resolution_y
    half_across = math.tan(data.angle / 2)  # the wider side gets the full angle
    half_up = half_across / aspect
    width = high[0] - low[0] + 2 * CAMERA_MARGIN_M
    height = high[2] + CAMERA_MARGIN_M
    distance = max(width / 2 / half_across, height / 2 / half_up) + (high[1] - low[1]) / 2
    target = Vector(((low[0] + high[0]) / 2, (low[1] + high[1]) / 2, high[2] / 2))
    pitch = math.radians(CAMERA_PITCH_DEG)
    camera.location = target + distance * Vector((0.0, -math.cos(pitch), math.sin(pitch)))
    camera.rotation_euler = (target - camera.location).to_track_quat("-Z", "Y").to_euler()
    data.clip_end = max(100.0, 4 * distance)
    scene.camera = camera


def add_lighting(scene):
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), 0.0, math.radians(30))
    scene.collection.objects.link(sun)
    scene.world = bpy.data.worlds.new("world")  # the empty scene has none: renders would be black
    scene.world.color = WORLD_GREY


def save_blend(job, scene):
    if job["audio"]:
        add_music(scene, job["audio"])
    low, high = job["bounds"]
    add_floor(scene, low, high)
    add_camera(scene, low, high)
    add_lighting(scene)
    scene.frame_set(1)
    bpy.ops.wm.save_as_mainfile(filepath=job["blend"], compress=True)


def main(job_path):
    with open(job_path) as f:
        job = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    make_importers_work()
    scene = bpy.context.scene
    set_frame_rate(scene, job["fps"])
    armatures = import_dancers(job, scene)
    if job["fbx"]:  # the dancers alone, the take's time 0 on motion frame 0
        scene.frame_start, scene.frame_end = 0, job["frames"] - 1
        export_fbx(job["fbx"])
    if job["blend"]:
        for armature in armatures:
            retime_keys(armature, 1, 1)
        scene.frame_start, scene.frame_end = 1, job["frames"]
        save_blend(job, scene)


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1])
