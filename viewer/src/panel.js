// The side panel: per run, the step's time, each aux UAV's line of sight, distance error and
// active tasks, and the sampler's state when the run has diagnostics.
import { distanceError } from './data.js';
import { uavColor } from './colors.js';

function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

function swatch(i) {
  const s = el('span', { class: 'sl-swatch' });
  s.style.background = `#${uavColor(i).toString(16).padStart(6, '0')}`;
  return s;
}

function fmt(x, digits = 2) {
  return Number.isFinite(x) ? x.toFixed(digits) : '–';
}

// Tasks whose rows are active at decision step s, by priority in the UAV's stack (names from
// the file): "3 los (0.42)" for a partly active row.
function activeTasks(diag, uav, s) {
  const u = diag.uavs[uav];
  const n = diag.taskNames.length;
  const parts = [];
  u.tasks.forEach((name, rank) => {
    const h = u.activation[n * s + diag.taskNames.indexOf(name)];
    if (h > 0) parts.push(h >= 0.995 ? `${rank + 1} ${name}` : `${rank + 1} ${name} (${h.toFixed(2)})`);
  });
  return parts.join(', ');
}

export class RunPanel {
  constructor(container, run, index) {
    this.run = run;
    const section = el('section', { 'data-run': String(index) });
    section.appendChild(el('h2', {}, run.label));
    this.time = el('div', { class: 'sl-time' });
    section.appendChild(this.time);
    const table = el('table');
    const head = el('tr');
    for (const h of ['UAV', 'line of sight', 'dist. err']) head.appendChild(el('th', {}, h));
    table.appendChild(head);
    this.rows = [];
    for (let i = 1; i < run.uavs.length; i++) {
      const tr = el('tr', { 'data-uav': run.uavs[i].name });
      const name = el('td');
      name.appendChild(swatch(i));
      name.appendChild(document.createTextNode(run.uavs[i].name));
      const los = el('td', { class: 'sl-los' });
      const err = el('td', { class: 'sl-dist' });
      tr.append(name, los, err);
      table.appendChild(tr);
      this.rows.push({ aux: i, los, err });
    }
    section.appendChild(table);
    this.diag = null;
    if (run.diagnostics) {
      section.appendChild(el('h3', {}, 'Task hierarchy and sampler'));
      const dt = el('table');
      const h = el('tr');
      for (const x of ['UAV', 'active tasks', 'ESS', 'λ', 'clamped']) h.appendChild(el('th', {}, x));
      dt.appendChild(h);
      this.diag = run.uavs.map((u, i) => {
        const tr = el('tr');
        const name = el('td');
        name.appendChild(swatch(i));
        name.appendChild(document.createTextNode(u.name));
        const cells = { tasks: el('td', { class: 'sl-tasks' }), ess: el('td'), lambda: el('td'), clamped: el('td') };
        tr.append(name, cells.tasks, cells.ess, cells.lambda, cells.clamped);
        dt.appendChild(tr);
        return cells;
      });
      section.appendChild(dt);
      this.terms = el('div', { class: 'sl-muted' });
      section.appendChild(this.terms);
    } else {
      section.appendChild(el('p', { class: 'sl-muted' }, 'No diagnostics.jsonl: run with --diagnostics for tasks, sampler state, viewpoints and rollouts.'));
    }
    container.appendChild(section);
  }

  update(k) {
    const run = this.run;
    this.time.textContent = `t = ${run.t[k].toFixed(2)} s   step ${k} / ${run.states - 1}`;
    for (const r of this.rows) {
      const occluded = run.uavs[r.aux].occluded[k] > 0.5;
      r.los.textContent = occluded ? `occluded (${run.uavs[r.aux].volume[k].toFixed(2)} m³)` : 'clear';
      r.los.className = `sl-los ${occluded ? 'sl-occluded' : 'sl-clear'}`;
      r.err.textContent = `${distanceError(run, r.aux, k).toFixed(2)} m`;
    }
    if (!this.diag) return;
    const diag = run.diagnostics;
    const s = Math.min(k, diag.steps - 1);
    this.diag.forEach((cells, i) => {
      const d = diag.uavs[i];
      cells.tasks.textContent = activeTasks(diag, i, s);
      cells.ess.textContent = fmt(d.ess[s], 0);
      cells.lambda.textContent = fmt(d.lambda[s], 2);
      cells.clamped.textContent = Number.isFinite(d.clampedFraction[s]) ? `${(100 * d.clampedFraction[s]).toFixed(1)}%` : '–';
    });
    const lines = [];
    diag.uavs.forEach((d, i) => {
      if (!Number.isFinite(d.weightedCost[s])) return;
      const n = diag.termNames.length;
      const terms = diag.termNames
        .map((name, j) => [name, d.terms[n * s + j]])
        .filter(([, v]) => Math.abs(v) > 1e-9)
        .map(([name, v]) => `${name} ${v.toFixed(1)}`)
        .join(', ');
      lines.push(`${run.uavs[i].name}: weighted cost ${d.weightedCost[s].toFixed(1)} = ${terms}`);
    });
    this.terms.textContent = lines.join('\n');
    this.terms.style.whiteSpace = 'pre-line';
  }
}
