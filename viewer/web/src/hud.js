// The page around the 3D view: title, dancer legend, close-pair readout, notices and the
// play / scrub controls.

function formatTime(seconds) {
  const minutes = Math.floor(seconds / 60);
  return `${minutes}:${(seconds - 60 * minutes).toFixed(2).padStart(5, '0')}`;
}

export class Hud {
  constructor(document, scene) {
    this.scene = scene;
    this.element = (id) => document.getElementById(id);
    this.element('title').textContent = scene.title;
    this.fillLegend(document);
    this.playButton = this.element('play');
    this.scrub = this.element('scrub');
    this.scrub.max = String(scene.frames - 1);
    this.shown = {};
    this.markEdits(document);
  }

  // The spans `troupe edit` regenerated, as bars along the scrub line (one row per edit).
  markEdits(document) {
    const bar = this.element('edits-bar');
    this.scene.edits.forEach((edit, i) => {
      const mark = document.createElement('div');
      mark.className = 'edit-span';
      mark.style.left = `${(100 * edit.firstFrame) / this.scene.frames}%`;
      mark.style.width = `${(100 * (edit.endFrame - edit.firstFrame)) / this.scene.frames}%`;
      mark.style.top = `${4 * i}px`;
      mark.title = `Edit ${i + 1}: dancers ${edit.dancers.map((d) => d + 1).join(', ')} regenerated`;
      bar.append(mark);
    });
  }

  // Which edits regenerated what is on stage at `frame`.
  editNote(frame) {
    const here = this.scene.edits
      .map((edit, i) => ({ edit, i }))
      .filter(({ edit }) => frame >= edit.firstFrame && frame < edit.endFrame);
    if (here.length === 0) return '';
    return 'Regenerated here: ' +
      here.map(({ edit, i }) => `edit ${i + 1} (dancer${edit.dancers.length > 1 ? 's' : ''} ` +
        `${edit.dancers.map((d) => d + 1).join(', ')})`).join('; ');
  }

  fillLegend(document) {
    const legend = this.element('legend');
    this.scene.colors.forEach((color, c) => {
      const item = document.createElement('span');
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = color;
      item.append(swatch, `Dancer ${c + 1}`);
      legend.append(item);
    });
  }

  // Wires the controls: `actions` has toggle(), seekFrame(frame) and step(delta).
  bind(actions) {
    this.playButton.addEventListener('click', () => actions.toggle());
    this.scrub.addEventListener('input', () => actions.seekFrame(Number(this.scrub.value)));
    window.addEventListener('keydown', (event) => {
      if (event.target instanceof HTMLInputElement && event.key !== ' ') return;
      if (event.key === ' ') actions.toggle();
      else if (event.key === 'ArrowRight') actions.step(1);
      else if (event.key === 'ArrowLeft') actions.step(-1);
      else if (event.key === 'Home') actions.seekFrame(0);
      else return;
      event.preventDefault();
    });
  }

  // Writes only what changed, so an idle page does no DOM work.
  show({ frame, time, playing, pairs, notice }) {
    const { frames, fps } = this.scene;
    this.set('frame-readout', `frame ${frame + 1} / ${frames}`);
    this.set('time-readout', `${formatTime(time)} / ${formatTime(frames / fps)}`);
    this.set('close-pairs', pairs.length === 0 ? '' : `Too close (< ${this.scene.minDistance} m): ` +
      pairs.map(({ a, b, distance }) => `${a + 1}\u2013${b + 1} ${distance.toFixed(2)} m`).join(', '));
    this.set('notice', notice);
    this.set('edit-note', this.editNote(frame));
    this.playButton.textContent = playing ? 'Pause' : 'Play';
    if (document.activeElement !== this.scrub) this.scrub.value = String(frame);
  }

  set(id, text) {
    if (this.shown[id] === text) return;
    this.shown[id] = text;
    this.element(id).textContent = text;
  }
}
