// The inset top-down floor map: a metre grid, every dancer's whole path faintly, a bright trail of
// the last seconds, the dancers now, and red links between pairs that are too close. Troupe's
// floor is x-y, drawn with x to the right and y up, as seen from above.
import { floorBounds, rootOnFloor } from './scene_data.js';

const TRAIL_SECONDS = 2;
const MARGIN_METRES = 0.6;

export class FloorMap {
  constructor(canvas, scene) {
    this.canvas = canvas;
    this.scene = scene;
    const ratio = window.devicePixelRatio || 1;
    const cssSize = canvas.clientWidth || 240;
    canvas.width = canvas.height = Math.round(cssSize * ratio);
    this.size = canvas.width;
    this.fitToPaths(floorBounds(scene));
    this.background = this.drawBackground();
  }

  fitToPaths(bounds) {
    const span = Math.max(bounds.maxX - bounds.minX, bounds.maxY - bounds.minY, 1) + 2 * MARGIN_METRES;
    this.pixelsPerMetre = this.size / span;
    this.centerX = (bounds.minX + bounds.maxX) / 2;
    this.centerY = (bounds.minY + bounds.maxY) / 2;
  }

  toCanvas(x, y) {
    const half = this.size / 2;
    return [half + (x - this.centerX) * this.pixelsPerMetre, half - (y - this.centerY) * this.pixelsPerMetre];
  }

  // The grid and the full paths never change: draw them once.
  drawBackground() {
    const layer = document.createElement('canvas');
    layer.width = layer.height = this.size;
    const g = layer.getContext('2d');
    g.fillStyle = '#12141a';
    g.fillRect(0, 0, this.size, this.size);
    this.drawGrid(g);
    g.globalAlpha = 0.28;
    for (let c = 0; c < this.scene.dancers; ++c) this.drawPath(g, c, 0, this.scene.frames - 1, 1);
    g.globalAlpha = 1;
    return layer;
  }

  drawGrid(g) {
    const metres = this.size / this.pixelsPerMetre;
    const [left, top] = [this.centerX - metres / 2, this.centerY + metres / 2];
    g.strokeStyle = '#2c313c';
    g.lineWidth = 1;
    g.beginPath();
    for (let x = Math.ceil(left); x <= left + metres; ++x) {
      const [px] = this.toCanvas(x, 0);
      g.moveTo(px, 0); g.lineTo(px, this.size);
    }
    for (let y = Math.ceil(top - metres); y <= top; ++y) {
      const [, py] = this.toCanvas(0, y);
      g.moveTo(0, py); g.lineTo(this.size, py);
    }
    g.stroke();
    g.fillStyle = '#6b7280';
    g.font = `${Math.round(this.size / 24)}px system-ui, sans-serif`;
    g.fillText('1 m grid', 6, this.size - 6);
  }

  drawPath(g, dancer, from, to, widthScale) {
    g.strokeStyle = this.scene.colors[dancer];
    g.lineWidth = widthScale * Math.max(1, this.size / 160);
    g.lineJoin = g.lineCap = 'round';
    g.beginPath();
    for (let t = from; t <= to; ++t) {
      const [px, py] = this.toCanvas(...rootOnFloor(this.scene, dancer, t));
      if (t === from) g.moveTo(px, py); else g.lineTo(px, py);
    }
    g.stroke();
  }

  draw(frame, pairs) {
    const g = this.canvas.getContext('2d');
    g.drawImage(this.background, 0, 0);
    const trailStart = Math.max(0, frame - Math.round(TRAIL_SECONDS * this.scene.fps));
    for (let c = 0; c < this.scene.dancers; ++c) this.drawPath(g, c, trailStart, frame, 2);
    this.drawPairLinks(g, frame, pairs);
    for (let c = 0; c < this.scene.dancers; ++c) this.drawDancer(g, c, frame);
  }

  drawPairLinks(g, frame, pairs) {
    g.strokeStyle = '#ff3b3b';
    g.lineWidth = Math.max(2, this.size / 90);
    for (const { a, b } of pairs) {
      g.beginPath();
      g.moveTo(...this.toCanvas(...rootOnFloor(this.scene, a, frame)));
      g.lineTo(...this.toCanvas(...rootOnFloor(this.scene, b, frame)));
      g.stroke();
    }
  }

  drawDancer(g, dancer, frame) {
    const [px, py] = this.toCanvas(...rootOnFloor(this.scene, dancer, frame));
    const radius = Math.max(4, this.size / 40);
    g.fillStyle = this.scene.colors[dancer];
    g.strokeStyle = '#ffffff';
    g.lineWidth = Math.max(1, this.size / 240);
    g.beginPath();
    g.arc(px, py, radius, 0, 2 * Math.PI);
    g.fill();
    g.stroke();
    g.fillStyle = '#000000';
    g.font = `bold ${Math.round(radius * 1.3)}px system-ui, sans-serif`;
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText(String(dancer + 1), px, py + 0.5);
    g.textAlign = 'start';
    g.textBaseline = 'alphabetic';
  }
}
