// Inserted into a copy of a report by test_report.sh and run by headless Chromium:
// checks that every image decoded to a picture that is not blank, that every plot
// is an SVG with a visible size and drawn paths, that every video can be read, and
// writes the outcome into the page (<pre id="report-check">), which --dump-dom prints.
window.addEventListener("load", async () => {
  const bad = [];
  const images = Array.from(document.images);
  for (const img of images) {
    const name = img.alt || img.src.slice(0, 40);
    if (!img.complete || img.naturalWidth === 0 || img.naturalHeight === 0) {
      bad.push("image not decoded: " + name);
      continue;
    }
    // Not blank: many colours on a 64 x 64 copy.
    const c = document.createElement("canvas");
    c.width = c.height = 64;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0, 64, 64);
    const px = g.getImageData(0, 0, 64, 64).data;
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    if (colours.size < 16) bad.push("image nearly blank (" + colours.size + " colours): " + name);
  }
  const plots = Array.from(document.querySelectorAll("figure.plot"));
  for (const f of plots) {
    const svg = f.querySelector("svg");
    const name = f.dataset.name;
    if (!svg) { bad.push("plot without svg: " + name); continue; }
    const box = svg.getBoundingClientRect();
    const paths = svg.querySelectorAll("path, use").length;
    if (box.width < 200 || box.height < 200 || paths < 50)
      bad.push("plot empty (" + Math.round(box.width) + "x" + Math.round(box.height) + ", " + paths + " paths): " + name);
  }
  const videos = Array.from(document.querySelectorAll("video"));
  await Promise.all(videos.map(v => new Promise(done => {
    if (v.readyState >= 1) return done();
    v.addEventListener("loadedmetadata", done);
    v.addEventListener("error", done);
    setTimeout(done, 5000);
  })));
  for (const v of videos)
    if (v.error || v.readyState < 1 || !(v.duration > 0))
      bad.push("video not readable (" + (v.error ? "error " + v.error.code : "readyState " + v.readyState) + ")");
  const out = document.createElement("pre");
  out.id = "report-check";
  out.textContent = (bad.length ? "FAIL" : "ok") + " images=" + images.length + " plots=" + plots.length +
                    " videos=" + videos.length + (bad.length ? ": " + bad.join("; ") : "");
  document.body.appendChild(out);
});
