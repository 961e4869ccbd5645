// Push-to-talk recording for the chat panel: the microphone through Web Audio (an
// AudioWorklet), kept as raw samples and encoded as a 16-bit PCM WAV file when the button is
// released. Raw PCM rather than MediaRecorder: MediaRecorder gives Opus in WebM or Ogg, which
// the server could only read with an extra decoder; a WAV file is read by the recogniser as
// it is (it resamples to its own 16 kHz). No build step.
"use strict";

class MicrophoneError extends Error {}

const Microphone = {
  // Why this page cannot record (null: it may ask for the microphone).
  unavailable() {
    if (!window.isSecureContext) {
      return "the browser gives the microphone only to secure pages: open this page on " +
        "127.0.0.1 or localhost, or serve it over https";
    }
    if (!navigator.mediaDevices || !navigator.mediaDevices.getUserMedia || !window.AudioWorkletNode) {
      return "this browser cannot record audio (no getUserMedia or AudioWorklet)";
    }
    return null;
  },

  // A one-line message for a getUserMedia failure.
  explain(error) {
    switch (error && error.name) {
      case "NotAllowedError":
      case "SecurityError":
        return "the browser denied the microphone: allow it for this page (the icon in the " +
          "address bar) and press the button again";
      case "NotFoundError":
      case "OverconstrainedError":
        return "no microphone found: connect one, or type instead";
      case "NotReadableError":
        return "the microphone cannot be opened (another program may be using it)";
      default:
        return "the microphone did not start: " + (error && error.message || error);
    }
  },
};

class Recorder {
  // onProgress(seconds) is called as samples arrive.
  constructor(onProgress) {
    this.onProgress = onProgress || (() => {});
    this.starting = null;
    this.context = null;
    this.loading = null;
  }

  get recording() { return this.starting !== null; }

  start() {
    this.starting = this._open();
    return this.starting;
  }

  // The audio context with the worklet loaded, made once: ready before the microphone opens,
  // so the first syllable is not lost while the module loads.
  async _context() {
    if (!this.context) {
      this.context = new AudioContext();
      this.loading = this.context.audioWorklet.addModule("/static/recorder-worklet.js");
    }
    await this.loading;
    await this.context.resume();
    return this.context;
  }

  async _open() {
    const why = Microphone.unavailable();
    if (why) throw new MicrophoneError(why);
    let context;
    try {
      context = await this._context();
    } catch (error) {
      this.context = null;
      throw new MicrophoneError("recording did not start: " + error.message);
    }
    let stream;
    try {
      // the recogniser expects the voice as it is: no echo cancelling, denoising or gain
      stream = await navigator.mediaDevices.getUserMedia({ audio: {
        channelCount: 1, echoCancellation: false, noiseSuppression: false,
        autoGainControl: false } });
    } catch (error) {
      throw new MicrophoneError(Microphone.explain(error));
    }
    const source = context.createMediaStreamSource(stream);
    const node = new AudioWorkletNode(context, "bahis-recorder");
    const chunks = [];
    let count = 0;
    node.port.onmessage = (event) => {
      chunks.push(event.data);
      count += event.data.length;
      this.onProgress(count / context.sampleRate);
    };
    source.connect(node);
    node.connect(context.destination); // pulls the graph; the worklet outputs silence
    return { stream, context, source, node, chunks };
  }

  // Stops and returns {wav: Blob, seconds}; the microphone is released.
  async stop() {
    if (!this.starting) throw new MicrophoneError("not recording");
    const opened = this.starting;
    this.starting = null;
    const { stream, context, source, node, chunks } = await opened;
    source.disconnect();
    node.disconnect();
    node.port.onmessage = null;
    stream.getTracks().forEach((track) => track.stop());
    await context.suspend();
    const total = chunks.reduce((sum, chunk) => sum + chunk.length, 0);
    const samples = new Float32Array(total);
    let at = 0;
    for (const chunk of chunks) { samples.set(chunk, at); at += chunk.length; }
    return { wav: encodeWav(samples, context.sampleRate), seconds: total / context.sampleRate };
  }

  // Stops without keeping anything (the page changes human, the dialogue restarts).
  async cancel() {
    if (this.starting) await this.stop().catch(() => {});
  }
}

// Mono Float32 samples in [-1, 1] as a 16-bit PCM WAV file.
function encodeWav(samples, rate) {
  const buffer = new ArrayBuffer(44 + 2 * samples.length);
  const view = new DataView(buffer);
  const text = (at, value) => { for (let i = 0; i < value.length; i++) view.setUint8(at + i, value.charCodeAt(i)); };
  text(0, "RIFF");
  view.setUint32(4, 36 + 2 * samples.length, true);
  text(8, "WAVE");
  text(12, "fmt ");
  view.setUint32(16, 16, true);       // the format chunk's size
  view.setUint16(20, 1, true);        // PCM
  view.setUint16(22, 1, true);        // one channel
  view.setUint32(24, rate, true);
  view.setUint32(28, 2 * rate, true); // bytes per second
  view.setUint16(32, 2, true);        // bytes per frame
  view.setUint16(34, 16, true);       // bits per sample
  text(36, "data");
  view.setUint32(40, 2 * samples.length, true);
  for (let i = 0; i < samples.length; i++) {
    const value = Math.max(-1, Math.min(1, samples[i]));
    view.setInt16(44 + 2 * i, value < 0 ? value * 0x8000 : value * 0x7fff, true);
  }
  return new Blob([buffer], { type: "audio/wav" });
}
