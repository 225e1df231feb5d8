// Licence-free bodies: a cylinder per bone and a sphere per joint (together they read as capsules)
// on whatever skeleton the scene carries, plus floor markers under each dancer and each foot.
// Everything is instanced, so a group costs a handful of draw calls whatever its size.
import * as THREE from 'three';
import { jointOffset, isContact } from './scene_data.js';

// Bone radii (metres) of SMPL's 24 joints, indexed by the bone's child joint; a rough adult build.
const SMPL_RADII = [
  0.07, 0.07, 0.07, 0.08, 0.055, 0.055, 0.08, 0.045, 0.045, 0.085, 0.035, 0.035,
  0.05, 0.05, 0.05, 0.1, 0.05, 0.05, 0.04, 0.04, 0.033, 0.033, 0.03, 0.03,
];
const DEFAULT_RADIUS = 0.045;
const CONTACT_COLOR = new THREE.Color('#ffe14d');
const CLOSE_COLOR = new THREE.Color('#ff3b3b');
const UP = new THREE.Vector3(0, 1, 0);

function radiusOf(scene, joint) {
  return scene.jointCount === SMPL_RADII.length ? SMPL_RADII[joint] : DEFAULT_RADIUS;
}

// Troupe Z-up (x, y, z) -> three.js Y-up (x, z, -y); see scene_data.js.
function readJoint(scene, dancer, frame, joint, target) {
  const o = jointOffset(scene, dancer, frame, joint);
  const j = scene.joints;
  return target.set(j[o], j[o + 2], -j[o + 1]);
}

function instanced(geometry, material, count) {
  const mesh = new THREE.InstancedMesh(geometry, material, Math.max(count, 1));
  mesh.count = count;
  mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  mesh.frustumCulled = false;  // instances move far from the geometry's own bounds
  return mesh;
}

export class Bodies {
  constructor(scene, group) {
    this.scene = scene;
    this.bones = [];
    for (let j = 0; j < scene.jointCount; ++j) if (scene.parents[j] >= 0) this.bones.push(j);
    this.dancerColors = scene.colors.map((hex) => new THREE.Color(hex));

    const material = new THREE.MeshStandardMaterial({ roughness: 0.55, metalness: 0.05 });
    const boneGeometry = new THREE.CylinderGeometry(1, 1, 1, 12).translate(0, 0.5, 0);
    const jointGeometry = new THREE.SphereGeometry(1, 16, 12);
    this.boneMesh = instanced(boneGeometry, material, scene.dancers * this.bones.length);
    this.jointMesh = instanced(jointGeometry, material.clone(), scene.dancers * scene.jointCount);

    const flat = new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.85, depthWrite: false });
    const ring = new THREE.RingGeometry(0.22, 0.27, 40).rotateX(-Math.PI / 2);
    const disc = new THREE.CircleGeometry(0.07, 20).rotateX(-Math.PI / 2);
    this.rootRings = instanced(ring, flat, scene.dancers);
    this.footGlows = instanced(disc, flat.clone(), scene.dancers * scene.contactJoints.length);
    for (let i = 0; i < this.footGlows.count; ++i) this.footGlows.setColorAt(i, CONTACT_COLOR);

    this.paintBodies();
    group.add(this.boneMesh, this.jointMesh, this.rootRings, this.footGlows);
    this.scratch = { a: new THREE.Vector3(), b: new THREE.Vector3(), m: new THREE.Matrix4(),
      q: new THREE.Quaternion(), s: new THREE.Vector3() };
  }

  paintBodies() {
    const { dancers, jointCount } = this.scene;
    for (let c = 0; c < dancers; ++c) {
      const color = this.dancerColors[c];
      for (let k = 0; k < this.bones.length; ++k) this.boneMesh.setColorAt(c * this.bones.length + k, color);
      for (let j = 0; j < jointCount; ++j) this.jointMesh.setColorAt(c * jointCount + j, color);
    }
  }

  // Poses every dancer at `frame`; dancers in `closeDancers` get a red floor ring.
  update(frame, closeDancers) {
    const { scene } = this;
    for (let c = 0; c < scene.dancers; ++c) {
      this.placeBones(c, frame);
      this.placeJoints(c, frame);
      this.placeRootRing(c, frame, closeDancers.has(c));
      this.placeFootGlows(c, frame);
    }
    for (const mesh of [this.boneMesh, this.jointMesh, this.rootRings, this.footGlows]) {
      mesh.instanceMatrix.needsUpdate = true;
      if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
    }
  }

  placeBones(dancer, frame) {
    const { a, b, m, q, s } = this.scratch;
    this.bones.forEach((joint, k) => {
      readJoint(this.scene, dancer, frame, this.scene.parents[joint], a);
      readJoint(this.scene, dancer, frame, joint, b);
      const direction = b.sub(a);
      const length = direction.length();
      const radius = radiusOf(this.scene, joint) * 0.8;
      q.setFromUnitVectors(UP, length > 1e-6 ? direction.divideScalar(length) : UP);
      m.compose(a, q, s.set(radius, length, radius));
      this.boneMesh.setMatrixAt(dancer * this.bones.length + k, m);
    });
  }

  placeJoints(dancer, frame) {
    const { a, m, q, s } = this.scratch;
    const { jointCount } = this.scene;
    q.identity();
    for (let j = 0; j < jointCount; ++j) {
      readJoint(this.scene, dancer, frame, j, a);
      const r = radiusOf(this.scene, j);
      m.compose(a, q, s.set(r, r, r));
      this.jointMesh.setMatrixAt(dancer * jointCount + j, m);
    }
    // Feet on the floor light up.
    this.scene.contactJoints.forEach((joint, foot) => {
      const color = isContact(this.scene, dancer, frame, foot) ? CONTACT_COLOR : this.dancerColors[dancer];
      this.jointMesh.setColorAt(dancer * jointCount + joint, color);
    });
  }

  placeRootRing(dancer, frame, isClose) {
    const { a, m, q, s } = this.scratch;
    readJoint(this.scene, dancer, frame, 0, a).setY(0.004);
    const scale = isClose ? 1.25 : 1;
    m.compose(a, q.identity(), s.set(scale, 1, scale));
    this.rootRings.setMatrixAt(dancer, m);
    this.rootRings.setColorAt(dancer, isClose ? CLOSE_COLOR : this.dancerColors[dancer]);
  }

  placeFootGlows(dancer, frame) {
    const { a, m, q, s } = this.scratch;
    const feet = this.scene.contactJoints;
    feet.forEach((joint, foot) => {
      readJoint(this.scene, dancer, frame, joint, a).setY(0.006);
      const size = isContact(this.scene, dancer, frame, foot) ? 1 : 0;  // zero scale hides it
      m.compose(a, q.identity(), s.set(size, 1, size));
      this.footGlows.setMatrixAt(dancer * feet.length + foot, m);
    });
  }
}
