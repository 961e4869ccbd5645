// The audio worklet of the push-to-talk recorder: hands every block of microphone samples
// (mono Float32, the audio context's rate) to the page, which keeps them until the button is
// released. Loaded by recorder.js with audioWorklet.addModule.
"use strict";

class BahisRecorder extends AudioWorkletProcessor {
  process(inputs) {
    const channels = inputs[0];
    if (channels && channels.length) {
      // the first channel: the recogniser takes mono (a stereo microphone's channels agree)
      this.port.postMessage(channels[0].slice(0));
    }
    return true;
  }
}

registerProcessor("bahis-recorder", BahisRecorder);
