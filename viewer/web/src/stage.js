// The 3D view: renderer, lights, a floor with a metre grid, an orbit camera framed on the whole
// dance, the bodies and red links between pairs of dancers that are too close.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { Bodies } from './bodies.js';
import { floorBounds, rootOnFloor } from './scene_data.js';

const LINK_HEIGHT = 0.02;  // metres above the floor, so the links never z-fight with it

function createFloor(bounds) {
  const span = Math.ceil(Math.max(bounds.maxX - bounds.minX, bounds.maxY - bounds.minY) + 4);
  const group = new THREE.Group();
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(span, span).rotateX(-Math.PI / 2),
    new THREE.MeshStandardMaterial({ color: '#3a3f4b', roughness: 0.95 }));
  const grid = new THREE.GridHelper(span, span, '#5b6272', '#4a505d');
  grid.position.y = 0.001;
  group.add(floor, grid);
  // Centre on the dance, snapped to whole metres so the grid lines stay on metre marks.
  group.position.set(Math.round((bounds.minX + bounds.maxX) / 2), 0, -Math.round((bounds.minY + bounds.maxY) / 2));
  return group;
}

function createLights(scene3d) {
  scene3d.add(new THREE.HemisphereLight('#ffffff', '#444455', 1.6));
  const sun = new THREE.DirectionalLight('#ffffff', 1.8);
  sun.position.set(3, 8, 5);
  scene3d.add(sun);
}

export class Stage {
  constructor(container, scene) {
    this.scene = scene;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.scene3d = new THREE.Scene();
    this.scene3d.background = new THREE.Color('#1c1f26');
    createLights(this.scene3d);
    const bounds = floorBounds(scene);
    this.scene3d.add(createFloor(bounds));
    this.bodies = new Bodies(scene, this.scene3d);
    this.links = this.createLinks();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.frameCamera(bounds);
    this.resize(container);
    window.addEventListener('resize', () => this.resize(container));
  }

  createLinks() {
    const pairs = (this.scene.dancers * (this.scene.dancers - 1)) / 2;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(Math.max(pairs, 1) * 6), 3));
    const links = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: '#ff3b3b' }));
    links.frustumCulled = false;
    this.scene3d.add(links);
    return links;
  }

  // Looks at the middle of the dance from the audience side (-y in Troupe, +z in three.js).
  frameCamera(bounds) {
    const cx = (bounds.minX + bounds.maxX) / 2;
    const cz = -(bounds.minY + bounds.maxY) / 2;
    const extent = Math.max(bounds.maxX - bounds.minX, bounds.maxY - bounds.minY, 2);
    const distance = 1.4 * extent + 3;
    this.controls.target.set(cx, 0.9, cz);
    this.camera.position.set(cx, 0.9 + 0.55 * distance, cz + distance);
    this.controls.update();
  }

  resize(container) {
    const width = container.clientWidth || window.innerWidth;
    const height = container.clientHeight || window.innerHeight;
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  update(frame, pairs) {
    const closeDancers = new Set(pairs.flatMap(({ a, b }) => [a, b]));
    this.bodies.update(frame, closeDancers);
    const positions = this.links.geometry.attributes.position;
    pairs.forEach(({ a, b }, i) => {
      const [ax, ay] = rootOnFloor(this.scene, a, frame);
      const [bx, by] = rootOnFloor(this.scene, b, frame);
      positions.setXYZ(2 * i, ax, LINK_HEIGHT, -ay);
      positions.setXYZ(2 * i + 1, bx, LINK_HEIGHT, -by);
    });
    positions.needsUpdate = true;
    this.links.geometry.setDrawRange(0, 2 * pairs.length);
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene3d, this.camera);
  }
}
