// Entry point of the viewer page: reads the embedded scene, builds the 3D stage, the floor map
// and the controls, then draws the frame the playback clock is at. window.troupeViewer exposes
// the state (and a few actions) for tests and curious users.
import { readScene } from './scene_data.js';
import { closePairs } from './proximity.js';
import { FloorMap } from './floor_map.js';
import { Hud } from './hud.js';
import { Playback } from './playback.js';
import { Stage } from './stage.js';

function createStage(container, scene) {
  try {
    return new Stage(container, scene);
  } catch (error) {
    console.warn('troupe viewer: no 3D view:', error);
    return null;  // e.g. no WebGL: the floor map and controls still work
  }
}

function createAudio(element, scene) {
  if (!scene.audioSrc) return null;
  element.src = scene.audioSrc;
  return element;
}

function start() {
  const scene = readScene(document.getElementById('troupe-scene'));
  const stage = createStage(document.getElementById('stage'), scene);
  const map = new FloorMap(document.getElementById('floor-map'), scene);
  const hud = new Hud(document, scene);
  const playback = new Playback(scene.frames / scene.fps, createAudio(document.getElementById('music'), scene));
  const state = { frame: 0, pairs: [], drawnFrame: -1 };

  const frameAt = (time) => Math.min(scene.frames - 1, Math.floor(time * scene.fps + 1e-6));
  const seekFrame = (frame) => playback.seek(Math.min(Math.max(frame, 0), scene.frames - 1) / scene.fps);
  const toggle = () => (playback.playing ? playback.pause() : playback.play());
  hud.bind({ toggle, seekFrame, step: (delta) => { playback.pause(); seekFrame(state.frame + delta); } });

  const draw = () => {
    const time = playback.time();
    state.frame = frameAt(time);
    if (state.frame !== state.drawnFrame) {
      state.pairs = closePairs(scene, state.frame);
      if (stage) stage.update(state.frame, state.pairs);
      map.draw(state.frame, state.pairs);
      state.drawnFrame = state.frame;
    }
    const notice = stage ? playback.notice : `3D view unavailable (no WebGL). ${playback.notice}`;
    hud.show({ frame: state.frame, time, playing: playback.playing, pairs: state.pairs, notice });
    if (stage) stage.render();
    requestAnimationFrame(draw);
  };

  window.troupeViewer = {
    dancers: scene.dancers,
    frames: scene.frames,
    fps: scene.fps,
    webgl: stage !== null,
    get frame() { return state.frame; },
    get time() { return playback.time(); },
    get playing() { return playback.playing; },
    get clock() { return playback.source; },
    get closePairs() { return state.pairs.map(({ a, b, distance }) => ({ a, b, distance })); },
    play: () => playback.play(),
    pause: () => playback.pause(),
    seekFrame,
  };
  draw();
}

start();
