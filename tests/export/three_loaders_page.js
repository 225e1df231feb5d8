// Runs in Chromium (bundled with three.js by three_loaders_test.mjs): loads Troupe's GLB and BVH
// with three.js's own loaders and reports what a three.js app would get: the skinned meshes and
// their skeletons, the clips, and the joints' world positions as the clip plays them.
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

// World positions [time][bone] = [x, y, z] of `bones` when the mixer on `root` plays `clip` at
// each of `times` (s), sampled as an app seeking would.
function posedBones(root, clip, bones, times) {
  const mixer = new AnimationMixer(root);
  const action = mixer.clipAction(clip);
  // Held on the last key at the end; repeating would wrap the final frame back to the first.
  action.setLoop(LoopOnce);
  action.clampWhenFinished = true;
  action.play();
  return times.map((time) => {
    mixer.setTime(time);
    root.updateMatrixWorld(true);
    return bones.map((bone) => bone.getWorldPosition(new Vector3()).toArray());
  });
}

function clipSummary(clip) {
  return {
    name: clip.name,
    duration: clip.duration,
    tracks: clip.tracks.map((track) => ({ name: track.name, times: Array.from(track.times) })),
  };
}

window.readGlb = async (base64, times) => {
  const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
  const gltf = await new GLTFLoader().parseAsync(bytes.buffer, '');
  const meshes = [];
  gltf.scene.traverse((object) => { if (object.isSkinnedMesh) meshes.push(object); });
  return {
    skeletons: new Set(meshes.map((mesh) => mesh.skeleton)).size,
    sceneRoots: gltf.scene.children.map((object) => object.name),
    meshes: meshes.map((mesh) => ({
      name: mesh.name,
      bones: mesh.skeleton.bones.map((bone) => bone.name),
      skeletonParent: mesh.skeleton.bones[0].parent.name,  // the node holding the dancer's skeleton
      joints: gltf.animations.length ? posedBones(gltf.scene, gltf.animations[0], mesh.skeleton.bones, times) : [],
    })),
    clips: gltf.animations.map(clipSummary),
  };
};

window.readBvh = (text, times) => {
  const { skeleton, clip } = new BVHLoader().parse(text);
  const joints = skeleton.bones.filter((bone) => bone.name !== 'ENDSITE');  // the loader's name for End Sites
  return {
    bones: skeleton.bones.length,
    joints: joints.map((bone) => bone.name),
    positions: posedBones(skeleton.bones[0], clip, joints, times),
    clip: clipSummary(clip),
  };
};
