// The live page of bahis serve: the plan from /api/world, one human's view and beliefs, her
// divergences, a chat as her; kept live by the /api/stream Server-Sent Events. No build step.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const state = { world: null, human: null, beliefs: [], divergences: [], dialogue: null,
                pointing: null, bounds: null, pending: null, rendered: 0 };

function el(name, attributes, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [key, value] of Object.entries(attributes || {})) node.setAttribute(key, value);
  if (parent) parent.appendChild(node);
  return node;
}

function X(x) { return x - state.bounds.x0; }
function Y(y) { return state.bounds.y1 - y; }

function box(parent, thing, cls, position) {
  const [x, y] = position || thing.position;
  const [hx, hy] = thing.half;
  return el("rect", { x: -hx, y: -hy, width: 2 * hx, height: 2 * hy, class: cls,
                      transform: `translate(${X(x)},${Y(y)}) rotate(${-thing.yaw_deg})` },
            parent);
}

// A label the server placed (the rules of bahis render: no label on another): its lines are
// stretched to exactly the width the server gave them, so the box it placed is the box drawn.
function drawLabel(parent, label) {
  const group = el("g", { class: `label label-${label.kind}`, "data-label": label.of }, parent);
  if (label.leader) {
    const [[ax, ay], [bx, by]] = label.leader;
    el("line", { x1: X(ax), y1: Y(ay), x2: X(bx), y2: Y(by), class: "leader" }, group);
  }
  const [x0, y0, x1, y1] = label.box;
  el("rect", { x: X(x0), y: Y(y1), width: x1 - x0, height: y1 - y0, class: "label-bg" }, group);
  for (const line of label.lines) {
    const text = el("text", { x: X(line.x), y: Y(line.y), "font-size": label.size,
                              textLength: line.width, lengthAdjust: "spacingAndGlyphs",
                              ...(label.bold ? { "font-weight": "bold" } : {}),
                              // inline: a style rule would win over a fill attribute
                              ...(label.colour ? { style: `fill: ${label.colour}` } : {}) },
                  group);
    text.textContent = line.text;
  }
  return group;
}

function point(thing) {
  state.pointing = state.pointing === thing.id ? null : thing.id;
  $("pointing").textContent = state.pointing ? `pointing at ${state.pointing} (sent with your ` +
    "next turn; click it again to stop)" : "";
  draw();
}

function draw() {
  const world = state.world;
  if (!world) return;
  const svg = $("plan");
  svg.replaceChildren();
  const rooms = world.rooms;
  const x0 = Math.min(...rooms.map((r) => r.min[0])) - 0.3;
  const x1 = Math.max(...rooms.map((r) => r.max[0])) + 0.3;
  const y0 = Math.min(...rooms.map((r) => r.min[1])) - 0.3;
  const y1 = Math.max(...rooms.map((r) => r.max[1])) + 0.3;
  state.bounds = { x0, y1 };
  svg.setAttribute("viewBox", `0 0 ${x1 - x0} ${y1 - y0}`);
  for (const room of rooms) {
    el("rect", { x: X(room.min[0]), y: Y(room.max[1]), width: room.max[0] - room.min[0],
                 height: room.max[1] - room.min[1], class: "room" }, svg);
  }
  const chosen = world.agents.find((a) => a.id === state.human);
  const hers = chosen ? chosen.colour : "#e07b00";
  if (chosen) {
    el("polygon", { points: chosen.view.map(([x, y]) => `${X(x)},${Y(y)}`).join(" "),
                    class: "cone", "data-cone": chosen.id, fill: hers, stroke: hers }, svg);
  }
  for (const wall of world.walls) {
    el("rect", { x: X(wall.min[0]), y: Y(wall.max[1]), width: wall.max[0] - wall.min[0],
                 height: wall.max[1] - wall.min[1], class: "wall" }, svg);
  }
  for (const item of world.furniture) {
    const node = box(svg, item, "furniture" + (item.open === false ? " closed" : "") +
                     (state.pointing === item.id ? " pointed" : ""));
    node.dataset.id = item.id;
    node.addEventListener("click", () => point(item));
    const title = el("title", {}, node);
    title.textContent = item.id;
  }
  for (const obj of world.objects) {
    const node = box(svg, obj, "object" + (state.pointing === obj.id ? " pointed" : ""));
    node.setAttribute("fill", obj.colour);
    node.dataset.id = obj.id;
    node.addEventListener("click", () => point(obj));
    const title = el("title", {}, node);
    title.textContent = obj.id;
  }
  const half = Object.fromEntries(world.objects.map((o) => [o.id, o]));
  for (const belief of state.beliefs) {
    if (!belief.differs || !half[belief.id]) continue;
    const thing = half[belief.id];
    const outline = box(svg, thing, "believed", belief.position);
    outline.setAttribute("stroke", hers);
    outline.dataset.believed = belief.id;
    el("line", { x1: X(belief.position[0]), y1: Y(belief.position[1]),
                 x2: X(belief.true_position[0]), y2: Y(belief.true_position[1]),
                 class: "belief-arrow", stroke: hers, "marker-end": "url(#arrow-head)" }, svg);
  }
  for (const agent of world.agents) {
    const cls = agent.kind === "robot" ? "agent-robot" : "agent-human";
    const [x, y] = agent.position;
    const yaw = agent.yaw_deg * Math.PI / 180;
    el("line", { x1: X(x), y1: Y(y), x2: X(x + 0.4 * Math.cos(yaw)), y2: Y(y + 0.4 * Math.sin(yaw)),
                 stroke: agent.colour, "stroke-width": 0.06 }, svg);
    el("circle", { cx: X(x), cy: Y(y), r: 0.2, class: cls, fill: agent.colour,
                   "data-agent": agent.id }, svg);
  }
  const head = el("marker", { id: "arrow-head", viewBox: "0 0 10 10", refX: 9, refY: 5,
                              markerWidth: 5, markerHeight: 5, orient: "auto-start-reverse" },
                  el("defs", {}, svg));
  el("path", { d: "M 0 0 L 10 5 L 0 10 z", fill: hers }, head);
  for (const label of world.labels) drawLabel(svg, label);
  const key = $("key");
  key.replaceChildren();
  for (const agent of world.agents) {
    const item = document.createElement("span");
    item.className = "key-item";
    item.innerHTML = `<svg width="12" height="12"><circle cx="6" cy="6" r="5"></circle></svg>`;
    item.querySelector("circle").setAttribute("fill", agent.colour);
    item.append(" " + agent.id + (agent.kind === "robot" ? " (the robot)" : ""));
    key.appendChild(item);
  }
  const rows = $("divergences").querySelector("tbody");
  rows.replaceChildren();
  for (const d of state.divergences) {
    const row = document.createElement("tr");
    for (const value of [d.subject, d.property, d.robot_value, d.agent_value]) {
      const cell = document.createElement("td");
      cell.textContent = value === null ? "—" : value;
      row.appendChild(cell);
    }
    rows.appendChild(row);
  }
  if (!state.divergences.length) {
    const row = document.createElement("tr");
    row.innerHTML = "<td colspan=4>none: the same beliefs as the robot</td>";
    rows.appendChild(row);
  }
  $("step").textContent = `step ${world.step}`;
  $("whose").textContent = state.human || "";
  state.rendered += 1;
  document.body.dataset.rendered = String(state.rendered);
  document.body.dataset.step = String(world.step);
}

async function refresh() {
  const [world, beliefs, divergences] = await Promise.all([
    api("/api/world" + (state.human ? "?agent=" + encodeURIComponent(state.human) : "")),
    state.human ? api("/api/beliefs?agent=" + state.human) : [],
    state.human ? api("/api/divergence?agent=" + state.human) : []]);
  Object.assign(state, { world, beliefs, divergences });
  draw();
}

function scheduleRefresh() {
  // a write publishes several events at once: one refresh for all of them
  if (state.pending) return;
  state.pending = setTimeout(() => { state.pending = null; refresh().catch(showError); }, 50);
}

function say(who, text, detail) {
  const line = document.createElement("div");
  line.className = who === "robot" ? "turn-robot" : "turn-user";
  line.textContent = (who === "robot" ? "robot: " : `${state.human}: `) + text;
  if (detail) {
    const act = document.createElement("span");
    act.className = "act";
    act.textContent = detail;
    line.appendChild(act);
  }
  $("chat").appendChild(line);
  $("chat").scrollTop = $("chat").scrollHeight;
  return line;
}

function showError(error) { say("robot", "(" + error.message + ")"); }

// The robot's turn in the chat; the dialogue ends with an executed command or a goodbye.
function answered(turn) {
  let detail = turn.summary_action;
  if (turn.executed) detail += ` — executes ${turn.executed.action} ` +
    `${turn.executed.object} to ${turn.executed.to}`;
  const line = say("robot", turn.text, detail);
  if (turn.executed || turn.summary_action === "bye") state.dialogue = null;
  return line;
}

async function startDialogue() {
  if (talk.recorder) await talk.recorder.cancel();
  $("chat").replaceChildren();
  $("speaker").textContent = state.human;
  try {
    const opened = await api("/api/dialogues", { user: state.human,
                                                  policy: params.get("policy") || "ba-hdc" });
    state.dialogue = opened.id;
    say("robot", opened.turn.text, opened.turn.summary_action);
  } catch (error) {
    state.dialogue = null;
    showError(error);
  }
}

function takePointing() {
  const gesture = state.pointing;
  state.pointing = null;
  $("pointing").textContent = "";
  return gesture;
}

async function submit(event) {
  event.preventDefault();
  const text = $("text").value.trim();
  if (!text) return;
  if (!state.dialogue) await startDialogue();
  if (!state.dialogue) return;
  say("user", text + (state.pointing ? ` [points at ${state.pointing}]` : ""));
  $("text").value = "";
  const gesture = takePointing();
  try {
    answered(await api(`/api/dialogues/${state.dialogue}/turns`, { text, gesture }));
  } catch (error) {
    showError(error);
  }
}

// ---------------------------------------------------------------- push-to-talk
// Hold the button while speaking (or tap it, speak, and tap it again): the recording goes to
// the server, which recognises it with the domain's recogniser; the answer is shown and,
// with "speak the answers", fetched as speech and played.
const talk = { recorder: null, pressedAt: 0, latched: false, busy: false, max: 30 };
const TAP_MS = 300;

function speechHint(text) { $("speech-hint").textContent = text || ""; }

function talkLabel(text) { $("talk").textContent = text || "Hold to talk"; }

function press(event) {
  if (event) event.preventDefault();
  if ($("talk").disabled || talk.busy) return;
  if (talk.recorder.recording) { if (talk.latched) release(); return; }
  talk.pressedAt = performance.now();
  talk.latched = false;
  speechHint("");
  $("talk").setAttribute("aria-pressed", "true");
  $("talk").dataset.seconds = "0";
  talkLabel("Opening the microphone…");
  talk.recorder.start().then(() => {
    if (talk.recorder.recording) {
      talkLabel(talk.latched ? "Listening… press again to send" : "Listening… release to send");
    }
  }, (error) => {
    talk.recorder.starting = null;
    $("talk").setAttribute("aria-pressed", "false");
    talkLabel();
    speechHint(error.message);
  });
}

function release(event) {
  if (event) event.preventDefault();
  if (!talk.recorder.recording) return;
  if (!talk.latched && performance.now() - talk.pressedAt < TAP_MS) {
    talk.latched = true; // a tap: record until the next one
    talkLabel("Listening… press again to send");
    return;
  }
  $("talk").setAttribute("aria-pressed", "false");
  talkLabel();
  talk.recorder.stop().then(({ wav, seconds }) => spoken(wav, seconds))
    .catch((error) => speechHint(error.message));
}

async function spoken(wav, seconds) {
  if (seconds < 0.2) {
    speechHint("too short: hold the button while you speak");
    return;
  }
  talk.busy = true;
  $("talk").disabled = true;
  try {
    if (!state.dialogue) await startDialogue();
    if (!state.dialogue) return;
    const pointing = state.pointing;
    const gesture = takePointing();
    const line = say("user", "(recognising…)");
    line.classList.add("spoken");
    const response = await fetch(`/api/dialogues/${state.dialogue}/speech` +
      (gesture ? "?gesture=" + encodeURIComponent(gesture) : ""), {
      method: "POST", body: wav,
      headers: { "Content-Type": "audio/wav",
                 ...(token() ? { Authorization: "Bearer " + token() } : {}) } });
    const data = await response.json();
    if (!response.ok) {
      line.remove();
      throw new Error(data.error || response.statusText);
    }
    const heard = data.heard.words.length ? data.heard.words[0] : null;
    line.firstChild.textContent = `${state.human} (spoken): ` +
      (heard ? heard.text : "(nothing recognised)") + (pointing ? ` [points at ${pointing}]` : "");
    const act = document.createElement("span");
    act.className = "act";
    act.textContent = heard ? `heard with confidence ${heard.confidence.toFixed(2)}` +
      (data.heard.words.length > 1 ? `; ${data.heard.words.length - 1} other hypotheses` : "") +
      ` (${seconds.toFixed(1)} s recorded)` : `${seconds.toFixed(1)} s recorded`;
    line.appendChild(act);
    line.dataset.heard = heard ? heard.text : "";
    const robot = answered(data.turn);
    if ($("speak-answers").checked) await play(data.speech, robot);
  } catch (error) {
    showError(error);
  } finally {
    talk.busy = false;
    $("talk").disabled = false;
  }
}

async function play(url, line) {
  try {
    const response = await fetch(url);
    if (!response.ok) throw new Error((await response.json()).error || response.statusText);
    const audio = new Audio(URL.createObjectURL(await response.blob()));
    line.dataset.audio = "fetched";
    audio.addEventListener("ended", () => { line.dataset.audio = "played"; });
    await audio.play();
    line.dataset.audio = "playing";
  } catch (error) {
    speechHint("the answer was not spoken: " + error.message);
  }
}

async function setUpTalk() {
  const button = $("talk");
  talk.recorder = new Recorder((seconds) => {
    button.dataset.seconds = seconds.toFixed(2);
    if (seconds >= talk.max) release();
  });
  button.addEventListener("pointerdown", (event) => {
    if (event.button !== 0) return;
    button.setPointerCapture(event.pointerId); // the release counts even off the button
    press(event);
  });
  button.addEventListener("pointerup", release);
  button.addEventListener("pointercancel", release);
  button.addEventListener("keydown", (event) => {
    if ((event.key === " " || event.key === "Enter") && !event.repeat) press(event);
  });
  button.addEventListener("keyup", (event) => {
    if (event.key === " " || event.key === "Enter") release(event);
  });
  let status = null;
  try { status = await api("/api/speech"); } catch (error) { /* an older server */ }
  const why = status ? status.recognition.reason || Microphone.unavailable()
    : "the server has no speech endpoint";
  if (why) {
    button.disabled = true;
    button.title = why;
    speechHint("Push-to-talk is off: " + why + ".");
  }
  if (status) {
    talk.max = status.max_seconds;
    if (!status.synthesis.available) {
      $("speak-answers").checked = false;
      $("speak-answers").disabled = true;
      if (!why) speechHint("Answers are shown, not spoken: " + status.synthesis.reason + ".");
    }
  }
  button.dataset.ready = why ? "no" : "yes";
}

function connect() {
  const stream = new EventSource("/api/stream");
  stream.onopen = () => { $("status").textContent = "live"; };
  stream.onerror = () => { $("status").textContent = "reconnecting…"; };
  for (const kind of ["facts", "divergence", "world"]) {
    stream.addEventListener(kind, scheduleRefresh);
  }
}

async function main() {
  $("token").value = params.get("token") || localStorage.getItem("bahis-token") || "";
  $("token").addEventListener("change", () => localStorage.setItem("bahis-token", token()));
  const agents = await api("/api/agents");
  const humans = agents.filter((a) => a.kind === "human").map((a) => a.id);
  for (const id of humans) {
    const option = document.createElement("option");
    option.value = option.textContent = id;
    $("human").appendChild(option);
  }
  state.human = params.get("human") && humans.includes(params.get("human"))
    ? params.get("human") : humans[0];
  $("human").value = state.human;
  $("human").addEventListener("change", () => {
    state.human = $("human").value;
    state.pointing = null;
    refresh().catch(showError);
    startDialogue();
  });
  $("say").addEventListener("submit", submit);
  $("restart").addEventListener("click", startDialogue);
  setUpTalk().catch(showError);
  connect();
  await refresh();
  $("scenario").textContent = state.world.name;
  await startDialogue();
}

main().catch(showError);
