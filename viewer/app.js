// The lsfm viewer page (served at / by `lsfm serve`, src/service/viewer.rs): lists jobs,
// submits one, follows its events, draws a section and its channel's spectra. Plain
// JavaScript, no libraries; everything it shows from the server is set as text
// (textContent), never parsed as markup.
"use strict";

const TOKEN_KEY = "lsfm-token";
const $ = (id) => document.getElementById(id);

/** Everything about the job on show. */
const view = {
  id: null,
  total: 0,
  done: new Set(),
  channels: [],
  labelColours: new Map(),
  watch: null,
  planes: new Map(),
  shown: null,
  zChosen: false,
};

class ApiFailure extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

function setStatus(text, isError = false) {
  const s = $("status");
  s.textContent = text;
  s.classList.toggle("error", isError);
}

/** fetch() on the API, with the token (if any) as the bearer header; throws ApiFailure
 *  with the server's message on a non-2xx answer. */
async function api(path, opts = {}) {
  const headers = new Headers(opts.headers || {});
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (token) headers.set("Authorization", "Bearer " + token);
  const r = await fetch(path, { ...opts, headers });
  if (!r.ok) {
    let message = `${r.status} ${r.statusText}`;
    try {
      const e = await r.json();
      const issues = (e.issues || []).map((i) => (i.path ? `${i.path}: ${i.message}` : i.message));
      message = [e.error, ...issues].join("\n");
    } catch (_) {
      // not JSON: keep the status line
    }
    throw new ApiFailure(r.status, message);
  }
  return r;
}

// ---- the job list ----

async function refreshJobs() {
  let jobs;
  try {
    jobs = (await (await api("/v1/jobs?limit=50")).json()).jobs;
  } catch (e) {
    setStatus("listing jobs: " + e.message, true);
    return;
  }
  const body = $("jobs").tBodies[0];
  body.replaceChildren();
  for (const j of jobs) {
    const tr = document.createElement("tr");
    tr.dataset.id = j.id;
    tr.classList.toggle("selected", j.id === view.id);
    const cells = [
      [j.name, "name"],
      [j.status, "status"],
      [`${j.progress.sections_done}/${j.progress.sections_total}`, "sections"],
      [j.created_at, "created"],
    ];
    for (const [text, cls] of cells) {
      const td = document.createElement("td");
      td.className = cls;
      td.textContent = String(text);
      tr.append(td);
    }
    tr.addEventListener("click", () => selectJob(j.id));
    body.append(tr);
  }
  setStatus(`${jobs.length} job(s)`);
}

// ---- submitting ----

async function loadScenes() {
  try {
    const { scenes } = await (await fetch("/viewer/scenes.json")).json();
    const sel = $("scene");
    for (const s of scenes) {
      const o = document.createElement("option");
      o.value = s.text;
      o.textContent = s.file;
      sel.append(o);
    }
  } catch (e) {
    setStatus("loading the bundled scenes: " + e.message, true);
  }
}

async function submitJob() {
  const err = $("submit-error");
  err.textContent = "";
  try {
    const r = await api("/v1/jobs", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: $("spec").value,
    });
    const accepted = await r.json();
    await refreshJobs();
    await selectJob(accepted.id);
  } catch (e) {
    err.textContent = e.message;
  }
}

// ---- following a job ----

/** Parses one Server-Sent Events block into { event, data }. */
function parseEvent(block) {
  let event = "message";
  const data = [];
  for (const line of block.split("\n")) {
    if (line.startsWith(":")) continue;
    const i = line.indexOf(":");
    const field = i < 0 ? line : line.slice(0, i);
    const value = i < 0 ? "" : line.slice(i + 1).replace(/^ /, "");
    if (field === "event") event = value;
    else if (field === "data") data.push(value);
  }
  return { event, data: data.join("\n") };
}

/** Follows /v1/jobs/{id}/events with fetch (EventSource cannot send the Authorization
 *  header), reconnecting until a terminal event or until `signal` aborts. */
async function follow(id, signal) {
  while (!signal.aborted) {
    let ended = false;
    try {
      const r = await api(`/v1/jobs/${encodeURIComponent(id)}/events`, {
        signal,
        headers: { Accept: "text/event-stream" },
      });
      const reader = r.body.pipeThrough(new TextDecoderStream()).getReader();
      let buf = "";
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buf += value.replace(/\r\n?/g, "\n");
        let k;
        while ((k = buf.indexOf("\n\n")) >= 0) {
          const ev = parseEvent(buf.slice(0, k));
          buf = buf.slice(k + 2);
          if (ev.data && onEvent(ev.event, JSON.parse(ev.data))) ended = true;
        }
      }
    } catch (e) {
      if (signal.aborted) return;
      if (e instanceof ApiFailure && e.status < 500) {
        setStatus("events: " + e.message, true);
        return;
      }
    }
    if (ended || signal.aborted) return;
    await new Promise((res) => setTimeout(res, 1000));
  }
}

/** One event of the job on show; true for the terminal one. */
function onEvent(kind, d) {
  if (d.id !== view.id) return false;
  view.total = d.sections_total;
  setProgress(d.sections_done, d.sections_total);
  if (kind === "section") {
    view.done.add(d.index);
    if (!view.zChosen) {
      // the first section to arrive is the one shown, until the user scrubs
      view.zChosen = true;
      $("z").value = String(d.index);
    }
    if (Number($("z").value) === d.index) drawSection();
    scheduleSpectra();
    updateZText();
    return false;
  }
  if (kind === "done" || kind === "failed" || kind === "cancelled") {
    setStatus(`job ${d.id} ${d.status}` + (d.error ? `: ${d.error}` : ""), kind !== "done");
    refreshJobs();
    scheduleSpectra();
    return true;
  }
  return false;
}

function setProgress(done, total) {
  const p = $("progress");
  p.max = Math.max(total, 1);
  p.value = done;
  $("progress-text").textContent = `${done} of ${total} sections`;
  $("z").max = String(Math.max(total - 1, 0));
}

async function selectJob(id) {
  if (view.watch) view.watch.abort();
  Object.assign(view, {
    id,
    total: 0,
    done: new Set(),
    channels: [],
    labelColours: new Map(),
    planes: new Map(),
    shown: null,
    zChosen: false,
  });
  for (const tr of $("jobs").tBodies[0].rows) tr.classList.toggle("selected", tr.dataset.id === id);
  clearCanvas($("section"));
  clearCanvas($("spectra"));
  $("channel").replaceChildren();
  let job;
  try {
    job = await (await api(`/v1/jobs/${encodeURIComponent(id)}`)).json();
  } catch (e) {
    setStatus(e.message, true);
    return;
  }
  $("job-title").textContent = `${job.name} (${job.id})`;
  setProgress(job.progress.sections_done, job.progress.sections_total);
  view.total = job.progress.sections_total;
  $("z").value = "0";
  updateZText();
  view.watch = new AbortController();
  follow(id, view.watch.signal);
}

// ---- the section ----

/** Channel names and label colours from the job's OME-Zarr metadata (once it exists). */
async function loadMeta() {
  if (view.channels.length) return true;
  const base = `/v1/jobs/${encodeURIComponent(view.id)}/zarr`;
  try {
    const root = await (await api(`${base}/zarr.json`)).json();
    view.channels = root.attributes.ome.omero.channels.map((c) => c.label);
  } catch (e) {
    $("section-text").textContent = `no OME-Zarr metadata to draw from (the job needs outputs.ome_zarr): ${e.message}`;
    return false;
  }
  const sel = $("channel");
  sel.replaceChildren();
  view.channels.forEach((name, i) => {
    const o = document.createElement("option");
    o.value = String(i);
    o.textContent = name;
    sel.append(o);
  });
  try {
    const lab = await (await api(`${base}/labels/label/zarr.json`)).json();
    for (const c of lab.attributes.ome["image-label"].colors || []) {
      view.labelColours.set(c["label-value"], c.rgba);
    }
  } catch (_) {
    // no colours: the page picks its own
  }
  return true;
}

/** A section's plane (channel index or "label"), fetched once. */
async function plane(z, layer) {
  const key = `${z}/${layer}`;
  if (!view.planes.has(key)) {
    const p = (async () => {
      const r = await api(`/v1/jobs/${encodeURIComponent(view.id)}/sections/${z}/pixels/${layer}`);
      const w = Number(r.headers.get("x-lsfm-width"));
      const h = Number(r.headers.get("x-lsfm-height"));
      const buf = await r.arrayBuffer();
      const data = r.headers.get("x-lsfm-sample-type") === "uint32" ? new Uint32Array(buf) : new Float32Array(buf);
      return { w, h, data };
    })();
    view.planes.set(key, p);
    p.catch(() => view.planes.delete(key));
  }
  return view.planes.get(key);
}

function updateZText() {
  const z = Number($("z").value);
  $("z-text").textContent = `section ${z} of 0–${Math.max(view.total - 1, 0)}` + (view.done.has(z) ? "" : " (not rendered yet)");
}

function clearCanvas(c) {
  c.getContext("2d").clearRect(0, 0, c.width, c.height);
}

function percentile(sorted, q) {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * (sorted.length - 1)))];
}

let drawing = Promise.resolve();
/** Draws the chosen section and channel (queued, so draws never interleave). */
function drawSection() {
  drawing = drawing.then(drawSectionNow, drawSectionNow);
  return drawing;
}

async function drawSectionNow() {
  const id = view.id;
  const z = Number($("z").value);
  updateZText();
  if (!id || !view.done.has(z)) {
    $("section-text").textContent = id ? `section ${z} is not rendered yet` : "";
    return;
  }
  if (!(await loadMeta())) return;
  const c = Number($("channel").value || 0);
  let img, labels;
  try {
    img = await plane(z, c);
    labels = $("overlay").checked ? await plane(z, "label") : null;
  } catch (e) {
    $("section-text").textContent = e.message;
    return;
  }
  if (id !== view.id) return;
  if ($("auto").checked) {
    const sorted = Float32Array.from(img.data).sort();
    $("cmin").value = String(percentile(sorted, 0.001));
    $("cmax").value = String(percentile(sorted, 0.999));
  }
  const lo = Number($("cmin").value) || 0;
  const hi = Number($("cmax").value);
  const span = hi > lo ? hi - lo : 1;
  const canvas = $("section");
  canvas.width = img.w;
  canvas.height = img.h;
  const ctx = canvas.getContext("2d");
  const out = ctx.createImageData(img.w, img.h);
  for (let i = 0; i < img.w * img.h; i++) {
    let v = Math.round(((img.data[i] - lo) / span) * 255);
    v = Math.max(0, Math.min(255, v));
    let [r, g, b] = [v, v, v];
    const l = labels ? labels.data[i] : 0;
    if (l) {
      const [lr, lg, lb] = labelColour(l);
      r = Math.round(0.55 * r + 0.45 * lr);
      g = Math.round(0.55 * g + 0.45 * lg);
      b = Math.round(0.55 * b + 0.45 * lb);
    }
    out.data.set([r, g, b, 255], 4 * i);
  }
  ctx.putImageData(out, 0, 0);
  view.shown = z;
  const name = view.channels[c] ?? String(c);
  $("section-text").textContent = `section ${z}, channel ${name}: expected photoelectrons ${lo.toPrecision(3)}–${hi.toPrecision(3)} shown black to white`;
}

const PALETTE = [[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48], [145, 30, 180], [70, 240, 240], [240, 50, 230]];
function labelColour(l) {
  return view.labelColours.get(l) || PALETTE[l % PALETTE.length];
}

// ---- the spectra ----

const CURVES = [
  ["emitted", "emitted", "#d62728"],
  ["film_unfiltered", "at the film", "#1f77b4"],
  ["film_filtered", "after the filter", "#2ca02c"],
];

let spectraTimer = null;
/** Redraws the spectra and the job list shortly after a burst of events. */
function scheduleSpectra() {
  clearTimeout(spectraTimer);
  spectraTimer = setTimeout(() => {
    drawSpectra();
    refreshJobs();
  }, 300);
}

async function drawSpectra() {
  const id = view.id;
  if (!id || view.done.size === 0) return;
  let spectra;
  try {
    spectra = await (await api(`/v1/jobs/${encodeURIComponent(id)}/spectra`)).json();
  } catch (e) {
    $("section-text").textContent = "spectra: " + e.message;
    return;
  }
  if (id !== view.id) return;
  const ch = spectra.channels[Number($("channel").value || 0)];
  if (ch) plotSpectra($("spectra"), ch);
}

/** Plots a channel's three spectra on a log axis, 4 decades below the largest value. */
function plotSpectra(canvas, ch) {
  const ctx = canvas.getContext("2d");
  const [W, H] = [canvas.width, canvas.height];
  const box = { x0: 60, y0: 30, x1: W - 15, y1: H - 35 };
  canvas.dataset.plotArea = [box.x0, box.y0, box.x1, box.y1].join(",");
  ctx.clearRect(0, 0, W, H);
  let top = 0;
  let [nmLo, nmHi] = [Infinity, -Infinity];
  for (const [key] of CURVES) {
    const s = ch.spectra[key];
    top = Math.max(top, ...s.values);
    nmLo = Math.min(nmLo, s.start_nm);
    nmHi = Math.max(nmHi, s.start_nm + s.step_nm * (s.values.length - 1));
  }
  ctx.fillStyle = "#222";
  ctx.font = "12px system-ui, sans-serif";
  if (!(top > 0)) {
    ctx.fillText("no light yet", box.x0 + 10, box.y0 + 20);
    return;
  }
  const logTop = Math.ceil(Math.log10(top));
  const logBottom = logTop - 4;
  const px = (nm) => box.x0 + ((nm - nmLo) / (nmHi - nmLo)) * (box.x1 - box.x0);
  const py = (v) => box.y1 - ((Math.log10(v) - logBottom) / (logTop - logBottom)) * (box.y1 - box.y0);
  // axes, ticks
  ctx.strokeStyle = "#999";
  ctx.lineWidth = 1;
  ctx.strokeRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
  ctx.textAlign = "center";
  for (let nm = Math.ceil(nmLo / 50) * 50; nm <= nmHi; nm += 50) ctx.fillText(String(nm), px(nm), box.y1 + 15);
  ctx.fillText("wavelength (nm)", (box.x0 + box.x1) / 2, H - 5);
  ctx.textAlign = "right";
  for (let e = logBottom; e <= logTop; e++) ctx.fillText(`1e${e}`, box.x0 - 5, py(10 ** e) + 4);
  // legend, above the plot
  ctx.textAlign = "left";
  let lx = box.x0;
  for (const [, label, colour] of CURVES) {
    ctx.fillStyle = colour;
    ctx.fillText("— " + label, lx, box.y0 - 10);
    lx += ctx.measureText("— " + label).width + 20;
  }
  ctx.fillStyle = "#222";
  ctx.fillText(`${ch.name}: ${ch.detected_photoelectrons.toPrecision(3)} photoelectrons detected`, lx, box.y0 - 10);
  // the curves, clipped to the plot
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
  ctx.clip();
  ctx.lineWidth = 2;
  const floor = 10 ** logBottom;
  for (const [key, , colour] of CURVES) {
    const s = ch.spectra[key];
    ctx.strokeStyle = colour;
    ctx.beginPath();
    let pen = false;
    s.values.forEach((v, i) => {
      if (!(v > floor)) {
        pen = false;
        return;
      }
      const [x, y] = [px(s.start_nm + i * s.step_nm), py(v)];
      if (pen) ctx.lineTo(x, y);
      else ctx.moveTo(x, y);
      pen = true;
    });
    ctx.stroke();
  }
  ctx.restore();
}

// ---- wiring ----

function init() {
  const token = $("token");
  token.value = sessionStorage.getItem(TOKEN_KEY) || "";
  token.addEventListener("change", () => {
    if (token.value) sessionStorage.setItem(TOKEN_KEY, token.value);
    else sessionStorage.removeItem(TOKEN_KEY);
    refreshJobs();
  });
  $("refresh").addEventListener("click", refreshJobs);
  $("scene").addEventListener("change", (e) => {
    if (e.target.value) $("spec").value = e.target.value;
  });
  $("submit").addEventListener("click", submitJob);
  $("z").addEventListener("input", () => {
    view.zChosen = true;
    drawSection();
  });
  $("channel").addEventListener("change", () => {
    drawSection();
    drawSpectra();
  });
  for (const id of ["cmin", "cmax"]) {
    $(id).addEventListener("change", () => {
      $("auto").checked = false;
      drawSection();
    });
  }
  $("auto").addEventListener("change", drawSection);
  $("overlay").addEventListener("change", drawSection);
  loadScenes();
  refreshJobs();
}

init();
