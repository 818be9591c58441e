"""DIR/report.json (every job: status, reason, files, stage times; the summary) and
DIR/index.html (the gallery: contact sheet, MP4 player, prompt, parts, seed, links to the files,
failures with their reasons). Both rewritten atomically after every finished job.
"""
import html
import time
from pathlib import Path

from ..atomic import write_json, write_text


def summary(results):
    out = {"done": 0, "skipped": 0, "failed": 0}
    for r in results:
        out[r["status"]] += 1
    return out


def write_report(out_dir, jobs, results, seconds, jobs_file=None):
    rows = []
    for job in jobs:
        r = results.get(job["name"]) or {"name": job["name"], "status": "pending",
                                          "reason": None, "files": [], "stages": {}}
        rows.append({**r, "prompt": job["prompt"], "parts": job["parts"], "seed": job["seed"],
                     "variations": job["variations"], "seconds_of_motion": job["seconds"],
                     "fps": job["fps"], "outputs": job["outputs"]})
    finished = [r for r in rows if r["status"] != "pending"]
    data = {"jobs_file": str(jobs_file) if jobs_file else None,
            "written": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "seconds": round(seconds, 3), "summary": summary(finished),
            "pending": len(rows) - len(finished), "jobs": rows}
    write_json(Path(out_dir) / "report.json", data)
    write_text(Path(out_dir) / "index.html", gallery(rows, data))


_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em;background:#f4f4f2;color:#222}
h1{font-size:1.4em} .summary{margin-bottom:1em}
.job{background:#fff;border-radius:8px;padding:1em;margin:0 0 1em;box-shadow:0 1px 3px #0002}
.job.failed{border-left:6px solid #c33} .job.pending{opacity:.6}
.takes{display:flex;flex-wrap:wrap;gap:1em}
.take{display:flex;flex-wrap:wrap;gap:.6em;align-items:flex-start}
.take img,.take video{max-width:640px;display:block} .broken{outline:3px solid #c33}
.reason{color:#b22;font-family:monospace} .meta{color:#555;font-size:.9em}
code{background:#eee;padding:0 .2em}
"""


# Says on the page whether every picture and video loaded (a moved or broken file shows at once;
# the gallery test reads the line in headless Chromium).
_MEDIA_CHECK = """<p id='media-status' class='meta'>media: checking</p>
<script>
(function () {
  const media = [...document.querySelectorAll('img, video')];
  let ok = 0, bad = [];
  const status = document.getElementById('media-status');
  function show() {
    status.textContent = 'media: ' + ok + '/' + media.length + ' loaded' +
      (bad.length ? '; failed: ' + bad.join(' ') : '');
  }
  media.forEach(function (m) {
    const src = m.getAttribute('src');
    const good = function () { ok += 1; show(); };
    const fail = function () { bad.push(src); m.classList.add('broken'); show(); };
    if (m.tagName === 'IMG') {
      if (m.complete) { (m.naturalWidth > 0 ? good : fail)(); }
      else { m.addEventListener('load', good); m.addEventListener('error', fail); }
    } else if (m.readyState >= 1) { good(); }
    else { m.addEventListener('loadeddata', good); m.addEventListener('error', fail); }
  });
  show();
})();
</script>"""


def _e(s):
    return html.escape(str(s), quote=True)


def gallery(rows, data):
    s = data["summary"]
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>Batch previews</title>"
             f"<style>{_CSS}</style></head><body><h1>Batch previews</h1>",
             f"<p class='summary'>{s['done']} done, {s['skipped']} skipped, {s['failed']} failed"
             + (f", {data['pending']} not run yet" if data["pending"] else "")
             + f" &middot; written {_e(data['written'])}</p>"]
    for r in rows:
        name = r["name"]
        parts.append(f"<div class='job {_e(r['status'])}' id='{_e(name)}'><h2>{_e(name)}</h2>")
        parts.append(f"<p><b>prompt</b> {_e(r['prompt']) or '<i>(none)</i>'}</p>")
        if r["parts"]:
            parts.append("<p class='meta'><b>parts</b> " + "; ".join(
                f"{_e(k)}: {_e(v)}" for k, v in r["parts"].items()) + "</p>")
        parts.append(f"<p class='meta'>seed {_e(r['seed'])} &middot; {_e(r['seconds_of_motion'])}"
                     f" s at {_e(r['fps'])} fps &middot; {_e(r['status'])}</p>")
        if r["status"] == "failed":
            parts.append(f"<p class='reason'>{_e(r['reason'])}</p>")
        files = r.get("files") or []
        sheets = [f for f in files if f.endswith(".png")]
        videos = {Path(f).stem: f for f in files if f.endswith(".mp4")}
        stems = [Path(f).stem for f in sheets] or list(videos)
        if stems:
            parts.append("<div class='takes'>")
            for stem in stems:
                parts.append("<div class='take'>")
                if f"{stem}.png" in sheets:
                    parts.append(f"<img src='{_e(name)}/{_e(stem)}.png' alt='{_e(stem)}'>")
                if stem in videos:
                    parts.append(f"<video controls muted preload='auto' "
                                 f"src='{_e(name)}/{_e(videos[stem])}'></video>")
                parts.append("</div>")
            parts.append("</div>")
        if files:
            parts.append("<p class='meta'>files: " + " ".join(
                f"<a href='{_e(name)}/{_e(f)}'>{_e(f)}</a>" for f in files) + "</p>")
        parts.append("</div>")
    parts.append(_MEDIA_CHECK)
    parts.append("</body></html>\n")
    return "\n".join(parts)
