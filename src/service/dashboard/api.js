// The service's API as the dashboard uses it: every call with the bearer token the user
// pasted (kept in sessionStorage, never sent elsewhere), problems parsed.

const TOKEN_KEY = "boomcuf.token";

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || "";
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

function headers(extra = {}) {
  const h = { ...extra };
  const t = token();
  if (t) h["Authorization"] = `Bearer ${t}`;
  return h;
}

/** An error answer: the status and the RFC 9457 problem (or a stand-in). */
export class ApiProblem extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

async function check(resp) {
  if (resp.ok) return resp;
  let problem;
  try {
    problem = await resp.json();
  } catch {
    problem = { title: resp.statusText, detail: `HTTP ${resp.status}` };
  }
  throw new ApiProblem(resp.status, problem);
}

export async function getJson(path) {
  const resp = await check(await fetch(path, { headers: headers({ Accept: "application/json" }) }));
  return resp.json();
}

export async function getText(path) {
  const resp = await check(await fetch(path, { headers: headers() }));
  return resp.text();
}

export async function getBlob(path) {
  const resp = await check(await fetch(path, { headers: headers() }));
  return resp.blob();
}

export async function postJson(path, body) {
  const resp = await check(
    await fetch(path, {
      method: "POST",
      headers: headers({ "Content-Type": "application/json", Accept: "application/json" }),
      body: JSON.stringify(body),
    }),
  );
  return resp.json();
}

/**
 * Reads the server-sent events of `path` with fetch (EventSource cannot send the token),
 * calling `onEvent(name, data)` for each; resolves when the stream ends, rejects on an
 * error answer. `signal` aborts.
 */
export async function streamEvents(path, onEvent, signal) {
  const resp = await check(
    await fetch(path, { headers: headers({ Accept: "text/event-stream" }), signal }),
  );
  const reader = resp.body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buffer += value.replace(/\r\n/g, "\n");
    let cut;
    while ((cut = buffer.indexOf("\n\n")) >= 0) {
      const block = buffer.slice(0, cut);
      buffer = buffer.slice(cut + 2);
      let name = "message";
      const data = [];
      for (const line of block.split("\n")) {
        if (line.startsWith("event:")) name = line.slice(6).trim();
        else if (line.startsWith("data:")) data.push(line.slice(5).replace(/^ /, ""));
      }
      if (data.length) onEvent(name, data.join("\n"));
    }
  }
}

/** Saves a file fetched with the token under `name`. */
export async function download(path, name) {
  const blob = await getBlob(path);
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
