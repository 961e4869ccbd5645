// The trial page of bahis serve --trial: the task card, the dialogue, the end question.
// The configuration the participant talks to is never sent to this page. No build step.
"use strict";

const trial = { id: null, user: null };

function phase(name) {
  // start -> dialogue -> question -> logged -> (next) dialogue ...
  document.body.dataset.phase = name;
  $("welcome").hidden = name !== "start";
  $("card").hidden = !["dialogue", "question"].includes(name);
  $("dialogue").hidden = !["dialogue", "question"].includes(name);
  $("question").hidden = name !== "question";
  $("logged").hidden = name !== "logged";
  $("text").disabled = name !== "dialogue";
  $("give-up").disabled = name !== "dialogue";
  $("say").querySelector("button").disabled = name !== "dialogue";
  if (name === "dialogue") $("text").focus();
}

function say(who, text) {
  const line = document.createElement("div");
  line.className = who === "robot" ? "turn-robot" : "turn-user";
  line.textContent = (who === "robot" ? "robot: " : "you: ") + text;
  $("chat").appendChild(line);
  $("chat").scrollTop = $("chat").scrollHeight;
}

function showError(error) { $("error").textContent = error.message; }

async function start(event) {
  if (event) event.preventDefault();
  $("error").textContent = "";
  const participant = $("participant").value.trim();
  const body = participant ? { participant } : {};
  try {
    const opened = await api("/api/trials", body);
    Object.assign(trial, { id: opened.id, user: opened.card.user });
    document.body.dataset.trial = opened.id;
    $("card-user").textContent = opened.card.user;
    $("card-request").textContent = opened.card.request;
    $("card-where").textContent = opened.card.where;
    $("progress").textContent = `trial ${opened.index + 1}`;
    $("chat").replaceChildren();
    phase("dialogue");
    say("robot", opened.turn.text);
  } catch (error) {
    showError(error);
  }
}

async function submit(event) {
  event.preventDefault();
  const text = $("text").value.trim();
  if (!text || !trial.id) return;
  say("user", text);
  $("text").value = "";
  try {
    const answer = await api(`/api/trials/${trial.id}/turns`, { text, gesture: null });
    say("robot", answer.turn.text);
    if (answer.done) phase("question");
  } catch (error) {
    showError(error);
  }
}

async function answer(completed) {
  try {
    await api(`/api/trials/${trial.id}/answer`, { completed });
    trial.id = null;
    phase("logged");
  } catch (error) {
    showError(error);
  }
}

function main() {
  $("participant").value = params.get("participant") || "";
  $("token").value = params.get("token") || "";
  $("begin").addEventListener("submit", start);
  $("say").addEventListener("submit", submit);
  $("give-up").addEventListener("click", () => phase("question"));
  $("answer-yes").addEventListener("click", () => answer(true));
  $("answer-no").addEventListener("click", () => answer(false));
  $("next").addEventListener("click", () => start());
  phase("start");
}

main();
