// The playback clock. With music it follows audio.currentTime, so motion and sound stay in sync
// however the browser schedules frames; without music, or when the browser refuses to play it
// (autoplay rules, no audio device, a missing file), it runs on the wall clock instead.

const STALL_SECONDS = 0.75;  // audio that has not moved for this long while "playing" is not playing

export class Playback {
  constructor(duration, audio) {
    this.duration = duration;
    this.audio = audio;
    this.playing = false;
    this.source = 'clock';
    this.pausedAt = 0;
    this.clockStart = 0;
    this.audioFailed = !audio;
    this.lastAudioTime = -1;
    this.lastAudioChange = 0;
    this.notice = audio ? '' : 'No music in this scene';
    if (audio) audio.addEventListener('error', () => this.fallBackToClock('the music file could not be loaded'));
  }

  now() { return performance.now() / 1000; }

  time() {
    if (!this.playing) return this.pausedAt;
    const t = this.source === 'audio' ? this.audioTime() : this.now() - this.clockStart;
    if (t >= this.duration) {
      this.pause();
      this.pausedAt = this.duration;
    }
    return Math.min(t, this.duration);
  }

  audioTime() {
    const t = this.audio.currentTime;
    if (this.audio.ended) {
      this.fallBackToClock('');  // the music is shorter than the dance: finish on the clock
    } else if (t !== this.lastAudioTime) {
      this.lastAudioTime = t;
      this.lastAudioChange = this.now();
    } else if (this.now() - this.lastAudioChange > STALL_SECONDS) {
      this.fallBackToClock('the music stalled');
    }
    return t;
  }

  play() {
    if (this.playing) return;
    if (this.pausedAt >= this.duration) this.pausedAt = 0;
    this.playing = true;
    this.runClockFrom(this.pausedAt);
    if (this.audioFailed || this.pausedAt >= this.audio.duration) return;  // duration is NaN until loaded
    this.audio.currentTime = this.pausedAt;
    this.audio.play().then(() => {
      if (!this.playing) return;
      this.source = 'audio';
      this.lastAudioTime = -1;
      this.lastAudioChange = this.now();
    }, () => {
      if (this.playing) this.fallBackToClock('the browser would not play the music');  // not a pause() abort
    });
  }

  pause() {
    if (!this.playing) return;
    this.pausedAt = this.time();
    this.playing = false;
    this.source = 'clock';
    if (this.audio) this.audio.pause();
  }

  seek(t) {
    const target = Math.min(Math.max(t, 0), this.duration);
    this.pausedAt = target;
    if (!this.playing) return;
    this.runClockFrom(target);
    if (this.source === 'audio') this.audio.currentTime = target;
  }

  runClockFrom(t) {
    this.clockStart = this.now() - t;
  }

  // An empty `reason` falls back for this run only; any other keeps the clock from now on.
  fallBackToClock(reason) {
    if (this.playing && this.source === 'audio') this.runClockFrom(this.audio.currentTime);
    this.source = 'clock';
    if (reason) {
      this.audioFailed = true;
      this.notice = `Playing without sound: ${reason}`;
    }
    this.audio.pause();
  }
}
