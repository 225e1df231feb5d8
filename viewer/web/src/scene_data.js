// The scene troupe embeds in viewer.html (src/viewer/viewer_page.cpp writes it): shapes, the
// skeleton, colours and the motion as base64 little-endian float32 joints and uint8 contacts.
// Troupe is Z-up (floor in x-y); three.js is Y-up, so a Troupe point (x, y, z) is drawn at
// three.js (x, z, -y), a proper rotation that keeps the dance un-mirrored.

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

export function readScene(element) {
  const raw = JSON.parse(element.textContent);
  const joints = new Float32Array(decodeBase64(raw.joints).buffer);
  const contacts = raw.contacts ? decodeBase64(raw.contacts) : new Uint8Array(raw.dancers * raw.frames * 4);
  const jointCount = raw.parents.length;
  if (joints.length !== raw.dancers * raw.frames * jointCount * 3) {
    throw new Error('scene: joints do not match the shape');
  }
  return {
    title: raw.title,
    dancers: raw.dancers,
    frames: raw.frames,
    fps: raw.fps,
    parents: raw.parents,
    jointCount,
    contactJoints: raw.contact_joints,
    colors: raw.colors,
    minDistance: raw.min_distance,
    edits: (raw.edits || []).map((e) => ({ dancers: e.dancers, firstFrame: e.first_frame, endFrame: e.end_frame })),
    audioSrc: raw.audio_src || '',
    joints,
    contacts,
  };
}

// Offset of joint j of dancer c at frame t in scene.joints.
export function jointOffset(scene, dancer, frame, joint) {
  return ((dancer * scene.frames + frame) * scene.jointCount + joint) * 3;
}

// Troupe's floor position (x, y) of dancer c's root at frame t.
export function rootOnFloor(scene, dancer, frame) {
  const o = jointOffset(scene, dancer, frame, 0);
  return [scene.joints[o], scene.joints[o + 1]];
}

export function isContact(scene, dancer, frame, foot) {
  return scene.contacts[(dancer * scene.frames + frame) * 4 + foot] !== 0;
}

// The smallest rectangle on the floor that holds every root at every frame.
export function floorBounds(scene) {
  let minX = Infinity, minY = Infinity, maxX = -Infinity, maxY = -Infinity;
  for (let c = 0; c < scene.dancers; ++c) {
    for (let t = 0; t < scene.frames; ++t) {
      const [x, y] = rootOnFloor(scene, c, t);
      minX = Math.min(minX, x); maxX = Math.max(maxX, x);
      minY = Math.min(minY, y); maxY = Math.max(maxY, y);
    }
  }
  return { minX, minY, maxX, maxY };
}
