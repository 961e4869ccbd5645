// The live page of bahis serve: the plan from /api/world, one human's view and beliefs, her
// divergences, a chat as her; kept live by the /api/stream Server-Sent Events. No build step.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const state = { world: null, human: null, beliefs: [], divergences: [], dialogue: null,
                pointing: null, bounds: null, pending: null, rendered: 0 };
const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);

function token() { return $("token").value || params.get("token") || ""; }

async function api(path, body) {
  const options = body === undefined ? {} : {
    method: "POST", body: JSON.stringify(body),
    headers: { "Content-Type": "application/json",
               ...(token() ? { Authorization: "Bearer " + token() } : {}) } };
  const response = await fetch(path, options);
  const data = await response.json();
  if (!response.ok) throw new Error(data.error || response.statusText);
  return data;
}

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

function label(parent, text, x, y, cls) {
  const node = el("text", { x: X(x), y: Y(y), class: cls, "text-anchor": "middle" }, parent);
  node.textContent = text;
  return node;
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
    label(svg, room.id, room.min[0] + 0.6, room.max[1] - 0.3, "room-label");
  }
  const chosen = world.agents.find((a) => a.id === state.human);
  if (chosen) {
    el("polygon", { points: chosen.view.map(([x, y]) => `${X(x)},${Y(y)}`).join(" "),
                    class: "cone", "data-cone": chosen.id }, svg);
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
    label(svg, item.id.replaceAll("_", " ").toLowerCase(), item.position[0],
          item.position[1] - 0.05, "thing-label");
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
    outline.setAttribute("stroke", thing.colour);
    outline.dataset.believed = belief.id;
    el("line", { x1: X(belief.position[0]), y1: Y(belief.position[1]),
                 x2: X(belief.true_position[0]), y2: Y(belief.true_position[1]),
                 class: "belief-arrow" }, svg);
    label(svg, `${state.human}: ${belief.id}`, belief.position[0], belief.position[1] - 0.3,
          "belief-label");
  }
  for (const agent of world.agents) {
    const cls = agent.kind === "robot" ? "agent-robot" : "agent-human";
    const [x, y] = agent.position;
    const yaw = agent.yaw_deg * Math.PI / 180;
    el("line", { x1: X(x), y1: Y(y), x2: X(x + 0.4 * Math.cos(yaw)), y2: Y(y + 0.4 * Math.sin(yaw)),
                 stroke: agent.kind === "robot" ? "#7b3fb0" : "#e07b00", "stroke-width": 0.06 },
       svg);
    el("circle", { cx: X(x), cy: Y(y), r: 0.2, class: cls, "data-agent": agent.id }, svg);
    label(svg, agent.id, x, y - 0.42, "agent-label " + cls);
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
    api("/api/world"),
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
}

function showError(error) { say("robot", "(" + error.message + ")"); }

async function startDialogue() {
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

async function submit(event) {
  event.preventDefault();
  const text = $("text").value.trim();
  if (!text) return;
  if (!state.dialogue) await startDialogue();
  if (!state.dialogue) return;
  say("user", text + (state.pointing ? ` [points at ${state.pointing}]` : ""));
  $("text").value = "";
  const gesture = state.pointing;
  state.pointing = null;
  $("pointing").textContent = "";
  try {
    const turn = await api(`/api/dialogues/${state.dialogue}/turns`, { text, gesture });
    let detail = turn.summary_action;
    if (turn.executed) detail += ` — executes ${turn.executed.action} ` +
      `${turn.executed.object} to ${turn.executed.to}`;
    say("robot", turn.text, detail);
    if (turn.executed || turn.summary_action === "bye") state.dialogue = null;
  } catch (error) {
    showError(error);
  }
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
  connect();
  await refresh();
  $("scenario").textContent = state.world.name;
  await startDialogue();
}

main().catch(showError);
