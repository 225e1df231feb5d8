// Pairs of dancers whose roots are closer on the floor (x-y distance) than the scene's threshold,
// the same measure as troupe's collision metrics.
import { rootOnFloor } from './scene_data.js';

export function closePairs(scene, frame) {
  const pairs = [];
  for (let a = 0; a < scene.dancers; ++a) {
    const [ax, ay] = rootOnFloor(scene, a, frame);
    for (let b = a + 1; b < scene.dancers; ++b) {
      const [bx, by] = rootOnFloor(scene, b, frame);
      const distance = Math.hypot(ax - bx, ay - by);
      if (distance < scene.minDistance) pairs.push({ a, b, distance });
    }
  }
  return pairs;
}
