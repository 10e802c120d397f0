// navrl report (navrl.eval.html_report): sortable tables and the episode replay viewer; no libraries.
"use strict";

function sortKey(cell) {
  const raw = cell.dataset.sort !== undefined ? cell.dataset.sort : cell.textContent.trim();
  const number = parseFloat(raw);
  return Number.isNaN(number) ? raw.toLowerCase() : number;
}

function makeSortable(table) {
  const headers = table.querySelectorAll("th");
  headers.forEach((th, column) => {
    th.addEventListener("click", () => {
      const dir = th.dataset.dir === "asc" ? "desc" : "asc";
      headers.forEach((h) => delete h.dataset.dir);
      th.dataset.dir = dir;
      const body = table.tBodies[0];
      const rows = Array.from(body.rows);
      rows.sort((a, b) => {
        const x = sortKey(a.cells[column]);
        const y = sortKey(b.cells[column]);
        const order = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : typeof x === "number" ? -1 : 1;
        return dir === "asc" ? order : -order;
      });
      rows.forEach((row) => body.appendChild(row));
    });
  });
}

const COLORS = ["#e8590c", "#c92a2a", "#f8f9fa", "#7048e8", "#1098ad", "#212529", "#2f9e44", "#f08c00", "#d6336c", "#4263eb"];

class Replay {
  constructor(root, data) {
    this.root = root;
    this.data = data;
    this.canvas = root.querySelector("canvas");
    this.context = this.canvas.getContext("2d");
    this.caseSelect = root.querySelector("select");
    this.slider = root.querySelector("input[type=range]");
    this.stepLabel = root.querySelector(".step");
    this.legend = root.querySelector(".legend");
    this.playButton = root.querySelector("button");
    this.timer = null;
    this.image = null;
    for (const key of Object.keys(data.cases)) {
      const option = document.createElement("option");
      option.value = key;
      option.textContent = `case ${key} (world ${data.cases[key].world})`;
      this.caseSelect.appendChild(option);
    }
    this.caseSelect.addEventListener("change", () => this.load(this.caseSelect.value));
    this.slider.addEventListener("input", () => this.draw());
    this.playButton.addEventListener("click", () => this.toggle());
    this.load(this.caseSelect.value);
  }

  load(key) {
    this.case = this.data.cases[key];
    this.paths = this.case.runs.map((run) => {
      const points = [];
      for (let i = 0; i + 1 < run.xy_cm.length; i += 2) points.push([run.xy_cm[i] / 100, run.xy_cm[i + 1] / 100]);
      return points;
    });
    const steps = Math.max(1, ...this.paths.map((p) => p.length));
    this.slider.max = String(steps - 1);
    this.slider.value = "0";
    this.view();
    this.legend.innerHTML = "";
    this.case.runs.forEach((run, i) => {
      const row = document.createElement("div");
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = COLORS[i % COLORS.length];
      swatch.style.border = "1px solid #555";
      row.appendChild(swatch);
      row.appendChild(document.createTextNode(`${run.method}: ${run.outcome} (${this.paths[i].length - 1} steps)`));
      this.legend.appendChild(row);
    });
    this.image = null;
    if (this.case.map) {
      const image = new Image();
      image.onload = () => { this.image = image; this.draw(); };
      image.src = this.case.map.png;
    }
    this.draw();
  }

  view() {
    let extent;
    if (this.case.map) {
      extent = this.case.map.extent;
    } else {
      const all = this.paths.flat().concat([this.case.start.slice(0, 2)], this.case.goal ? [this.case.goal] : []);
      const xs = all.map((p) => p[0]);
      const ys = all.map((p) => p[1]);
      extent = [Math.min(...xs) - 2, Math.max(...xs) + 2, Math.min(...ys) - 2, Math.max(...ys) + 2];
    }
    const [x0, x1, y0, y1] = extent;
    const scale = Math.min(this.canvas.width / (x1 - x0), this.canvas.height / (y1 - y0));
    this.extent = extent;
    this.scale = scale;
  }

  pixel(point) {
    const [x0, , , y1] = this.extent;
    return [(point[0] - x0) * this.scale, (y1 - point[1]) * this.scale];
  }

  draw() {
    const ctx = this.context;
    const t = Number(this.slider.value);
    ctx.fillStyle = "#fafbfc";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    if (this.image) {
      const [x0, x1, y0, y1] = this.extent;
      ctx.drawImage(this.image, 0, 0, (x1 - x0) * this.scale, (y1 - y0) * this.scale);
    }
    this.paths.forEach((path, i) => {
      const color = COLORS[i % COLORS.length];
      const upto = Math.min(t, path.length - 1);
      ctx.strokeStyle = color;
      ctx.lineWidth = 2;
      ctx.beginPath();
      for (let s = 0; s <= upto; s++) {
        const [u, v] = this.pixel(path[s]);
        if (s === 0) ctx.moveTo(u, v); else ctx.lineTo(u, v);
      }
      ctx.stroke();
      const [u, v] = this.pixel(path[upto]);
      ctx.fillStyle = color;
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.arc(u, v, 5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    });
    const [su, sv] = this.pixel(this.case.start);
    ctx.fillStyle = "#fff";
    ctx.strokeStyle = "#000";
    ctx.beginPath();
    ctx.arc(su, sv, 6, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    if (this.case.goal) {
      const [gu, gv] = this.pixel(this.case.goal);
      ctx.fillStyle = "#fa5252";
      ctx.beginPath();
      for (let k = 0; k < 10; k++) {
        const r = k % 2 === 0 ? 9 : 4;
        const a = -Math.PI / 2 + (k * Math.PI) / 5;
        ctx.lineTo(gu + r * Math.cos(a), gv + r * Math.sin(a));
      }
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
    }
    this.stepLabel.textContent = `step ${t} / ${this.slider.max}`;
  }

  toggle() {
    if (this.timer !== null) {
      clearInterval(this.timer);
      this.timer = null;
      this.playButton.textContent = "play";
      return;
    }
    this.playButton.textContent = "pause";
    this.timer = setInterval(() => {
      const next = Number(this.slider.value) + 1;
      this.slider.value = String(next > Number(this.slider.max) ? 0 : next);
      this.draw();
    }, 50);
  }
}

document.addEventListener("DOMContentLoaded", () => {
  document.querySelectorAll("table.sortable").forEach(makeSortable);
  const replays = JSON.parse(document.getElementById("navrl-replays").textContent);
  window.navrlReplays = [];
  document.querySelectorAll(".replay").forEach((root) => {
    window.navrlReplays.push(new Replay(root, replays[root.dataset.key]));
  });
});
