"""Drives the viewer page (viewer/, served at / by lsfm serve) in a real Chromium with
Playwright, for tests/viewer.rs: sets the token, picks a bundled scene, submits the given
job through the page, waits for its sections, and prints what it measured as JSON (the
Rust test asserts on it).

usage: viewer_browser.py BASE_URL TOKEN CHROMIUM JOB_JSON"""
import json
import sys

from playwright.sync_api import sync_playwright

base, token, chromium, job_text = sys.argv[1:5]
job = json.loads(job_text)
sections = job["stack"]["count"]
WAIT_MS = 90_000

# The section canvas: its size, the distinct grey levels, the share of non-black pixels
# and of coloured (r, g, b not all equal) ones.
SECTION_STATS = """() => {
  const c = document.getElementById("section");
  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
  const levels = new Set();
  let lit = 0, coloured = 0;
  for (let i = 0; i < d.length; i += 4) {
    levels.add(d[i] + 256 * d[i + 1] + 65536 * d[i + 2]);
    if (d[i] || d[i + 1] || d[i + 2]) lit++;
    if (d[i] !== d[i + 1] || d[i + 1] !== d[i + 2]) coloured++;
  }
  const n = d.length / 4;
  return { width: c.width, height: c.height, levels: levels.size, lit: lit / n, coloured: coloured / n };
}"""

# Pixels inside the spectra plot's frame close to each curve's colour.
SPECTRA_STATS = """() => {
  const c = document.getElementById("spectra");
  if (!c.dataset.plotArea) return null;
  const [x0, y0, x1, y1] = c.dataset.plotArea.split(",").map(Number);
  const d = c.getContext("2d").getImageData(x0 + 2, y0 + 2, x1 - x0 - 4, y1 - y0 - 4).data;
  const colours = { emitted: [214, 39, 40], film_unfiltered: [31, 119, 180], film_filtered: [44, 160, 44] };
  const out = {};
  for (const [k, [r, g, b]] of Object.entries(colours)) {
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i + 3] > 200 && Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) < 60) n++;
    }
    out[k] = n;
  }
  return out;
}"""

with sync_playwright() as p:
    browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
    # Playwright's waits evaluate strings, which the page's CSP (no eval) refuses; bypassing
    # it also means the escaping check below holds without the CSP's help
    page = browser.new_page(bypass_csp=True)
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    page.goto(base + "/")

    # without the token the list fails with the server's message
    page.wait_for_function(
        "document.getElementById('status').textContent.includes('missing bearer token')",
        timeout=WAIT_MS,
    )
    errors.clear()  # that 401 is logged by the browser; it was expected
    page.fill("#token", token)
    page.locator("#token").dispatch_event("change")
    page.wait_for_function(
        "document.getElementById('status').textContent.endsWith('job(s)')", timeout=WAIT_MS
    )

    # a bundled scene fills the editor
    page.wait_for_function("document.getElementById('scene').options.length > 1", timeout=WAIT_MS)
    page.select_option("#scene", label="gfp-beads.json")
    scene_name = json.loads(page.input_value("#spec"))["name"]

    # a bad job is refused with the server's message, shown as text
    page.fill("#spec", '{"version": 1}')
    page.click("#submit")
    page.wait_for_function(
        "document.getElementById('submit-error').textContent.length > 0", timeout=WAIT_MS
    )
    refusal = page.text_content("#submit-error")
    errors.clear()  # the 422 is logged by the browser too

    page.fill("#spec", job_text)
    page.click("#submit")
    page.wait_for_function(
        f"""() => {{
          const p = document.getElementById('progress');
          return p.max === {sections} && p.value === {sections};
        }}""",
        timeout=WAIT_MS,
    )
    page.wait_for_function(
        "document.getElementById('section-text').textContent.startsWith('section ')"
        " && document.getElementById('section-text').textContent.includes('channel')",
        timeout=WAIT_MS,
    )
    section = page.evaluate(SECTION_STATS)
    page.wait_for_function(f"({SPECTRA_STATS})() !== null", timeout=WAIT_MS)
    spectra = page.evaluate(SPECTRA_STATS)

    # the label overlay colours the labelled pixels
    page.check("#overlay")
    page.wait_for_function(f"({SECTION_STATS})().coloured > 0", timeout=WAIT_MS)
    overlay = page.evaluate(SECTION_STATS)

    # scrubbing z draws another section
    last = sections - 1
    page.evaluate(
        f"""() => {{
          const z = document.getElementById('z');
          z.value = '{last}';
          z.dispatchEvent(new Event('input'));
        }}"""
    )
    page.wait_for_function(
        f"document.getElementById('section-text').textContent.startsWith('section {last},')",
        timeout=WAIT_MS,
    )

    # the job's name, shown as text wherever it appears
    page.wait_for_function(
        "[...document.querySelectorAll('#jobs td.name')].some(td => td.textContent === "
        + json.dumps(job["name"])
        + ")",
        timeout=WAIT_MS,
    )
    escaping = page.evaluate(
        """(name) => ({
          images: document.querySelectorAll('#jobs img, #job-title img').length,
          in_list: [...document.querySelectorAll('#jobs td.name')].some(td => td.textContent === name),
          title: document.getElementById('job-title').textContent,
          script_ran: window.__xss !== undefined,
        })""",
        job["name"],
    )
    browser.close()

print(json.dumps({
    "scene_name": scene_name,
    "refusal": refusal,
    "section": section,
    "spectra": spectra,
    "overlay": overlay,
    "escaping": escaping,
    "errors": errors,
}))
