// bblib dashboard: reads the HTTP API (GET only, plus the read-only query) and shows the case
// bases, their counts, maturity statistics, plots and a query form. No external resources.
// URL: ?casebase=NAME selects a case base; ?query=JSON&submit=1 fills and sends the query form
// once the page has loaded; #token=T sets the read token (a fragment never reaches the server).
'use strict';

const state = { token: '', casebase: '', signature: '', schema: null, stats: null,
                autoSubmit: false, submitted: false, refreshing: false,
                plotGeneration: 0 };
const POLL_MS = 3000;

function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) node.setAttribute(key, value);
  for (const child of children) {
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

function fmt(value, digits = 4) {
  if (value === null || value === undefined) return '';
  if (typeof value !== 'number') return String(value);
  if (Number.isInteger(value)) return String(value);
  return Number(value.toPrecision(digits)).toString();
}

function setStatus(text, error) {
  const node = document.getElementById('status');
  node.textContent = text;
  node.className = error ? 'status error' : 'status';
}

async function request(path, options = {}) {
  const headers = Object.assign({}, options.headers || {});
  if (state.token) headers['Authorization'] = 'Bearer ' + state.token;
  const response = await fetch(path, Object.assign({}, options, { headers }));
  if (!response.ok) {
    let message = response.status + ' ' + response.statusText;
    try {
      const body = await response.json();
      if (body.error) message = response.status + ': ' + body.error.message;
    } catch (e) { /* not JSON */ }
    throw new Error(message);
  }
  return response;
}

async function getJson(path) { return (await request(path)).json(); }

function fillTable(table, header, rows) {
  table.replaceChildren();
  table.append(el('tr', {}, ...header.map((h) => el('th', {}, h))));
  for (const row of rows) {
    const tr = el('tr', row.attrs || {});
    for (const cell of row.cells) tr.append(el('td', cell.attrs || {}, cell.text ?? cell));
    table.append(tr);
  }
}

const COUNT_KEYS = ['behaviors', 'configurations', 'contexts', 'evaluations', 'experiences',
                    'aggregates', 'failures'];

function renderCaseBases(list) {
  const body = document.querySelector('#casebases tbody');
  body.replaceChildren();
  const select = document.getElementById('query-casebase');
  const chosen = select.value;
  select.replaceChildren();
  for (const cb of list) {
    const tr = el('tr', { 'data-casebase': cb.name }, el('td', {}, cb.name));
    for (const key of COUNT_KEYS) {
      tr.append(el('td', { 'data-count': key }, fmt(cb.counts[key] ?? 0)));
    }
    if (cb.name === state.casebase) tr.className = 'selected';
    tr.addEventListener('click', () => { state.casebase = cb.name; state.signature = ''; refresh(); });
    body.append(tr);
    select.append(el('option', { value: cb.name }, cb.name));
  }
  select.value = chosen || state.casebase;
}

function renderGroups(table, groups, what) {
  fillTable(table, [what, 'experiences', 'aggregates', 'contributions', 'failures', 'evaluations',
                    'contexts'],
            groups.map((g) => ({ cells: [g.name, fmt(g.experiences), fmt(g.aggregates),
                                         fmt(g.contributions), fmt(g.failures),
                                         fmt(g.evaluations), fmt(g.contexts)] })));
}

const GAP_TEXT = { forward: 'walks forwards', backward: 'walks backwards',
                   sideways_left: 'walks sideways (left)', sideways_right: 'walks sideways (right)',
                   turn_left: 'turns left', turn_right: 'turns right' };

// The heatmap's two state features: kept while the case base's features stay the same.
function fillHeatmapChoices(stats) {
  const features = stats.histograms.map((h) => h.feature);
  for (const [id, fallback] of [['heatmap-x', 0], ['heatmap-y', 1]]) {
    const select = document.getElementById(id);
    const known = Array.from(select.options).map((o) => o.value);
    if (known.join() === features.join()) continue;
    select.replaceChildren(...features.map((f) => el('option', { value: f }, f)));
    select.value = features[Math.min(fallback, features.length - 1)] || '';
  }
}

function renderStats(stats) {
  document.getElementById('detail').hidden = false;
  fillHeatmapChoices(stats);
  document.getElementById('detail-title').textContent =
      'Case base ' + stats.casebase + ': ' + stats.counts.evaluations + ' evaluations of ' +
      stats.counts.experiences + ' experiences';
  renderGroups(document.getElementById('per-setup'), stats.per_setup, 'setup');
  renderGroups(document.getElementById('per-source'), stats.per_source, 'source');
  const cov = stats.coverage;
  fillTable(document.getElementById('coverage'), ['feature', 'visited', 'bins', 'share'],
            cov.features.map((c) => ({ cells: [c.feature, fmt(c.visited), fmt(c.bins),
                                               fmt(100 * c.visited / c.bins, 3) + '%'] }))
                .concat([{ cells: ['joint', fmt(cov.visited_contexts), fmt(cov.joint_bins),
                                   fmt(100 * cov.joint, 3) + '%'] }]));
  const conf = stats.confidence;
  document.getElementById('confidence').textContent =
      conf.low_n + ' of ' + conf.evaluations + ' evaluations have n < ' + conf.min_n +
      '; standard error std/√n of the means (n ≥ 2):';
  fillTable(document.getElementById('confidence-table'), ['feature', 'unit', 'evaluations',
                                                          'median', 'max'],
            conf.features.map((f) => ({ cells: [f.feature, f.unit, fmt(f.count),
                                                fmt(f.median_se), fmt(f.max_se)] })));
  const sim = stats.sim_only;
  document.getElementById('sim-only').textContent =
      'Contexts known only from simulation: ' + sim.sim_only + ' of ' + sim.contexts +
      ' (' + fmt(100 * sim.share, 3) + '%)';
  const gaps = document.getElementById('gaps');
  gaps.replaceChildren();
  for (const g of stats.gaps) {
    let cls = 'ok', text = 'yes: ' + g.configurations + ' configuration(s)';
    if (!g.known) { cls = 'na'; text = 'no ' + g.feature + ' feature'; }
    else if (!g.in_range) { cls = 'na'; text = 'outside the schema range'; }
    else if (g.gap) { cls = 'gap'; text = 'GAP: no configuration (' + g.feature + ' beyond ' +
                                          fmt(g.threshold) + ')'; }
    else if (g.examples.length) text += ' (' + g.examples.join(', ') + ')';
    gaps.append(el('li', { class: cls, 'data-direction': g.direction },
                   (GAP_TEXT[g.direction] || g.direction) + ' — ' + text));
  }
  fillTable(document.getElementById('top-contexts'),
            ['context', 'contributions', 'evaluations', 'configurations', 'real'],
            stats.top_contexts.map((c) => ({ cells: [c.context.replaceAll(';', '; '),
                                                     fmt(c.contributions),
                                                     fmt(c.evaluations), fmt(c.configurations),
                                                     c.real ? 'yes' : 'no'] })));
}

async function renderPlots(stats) {
  const names = ['growth.svg', 'boxplot-action.svg', 'boxplot-meta.svg', 'coverage.svg']
      .concat(stats.histograms.map((h) => 'histogram-' + h.feature + '.svg'));
  const box = document.getElementById('plots');
  const base = '/v1/casebases/' + encodeURIComponent(stats.casebase) + '/plots/';
  // Only the latest call may draw: an older one still fetching must not overwrite it.
  const generation = ++state.plotGeneration;
  const x = document.getElementById('heatmap-x').value;
  const y = document.getElementById('heatmap-y').value;
  const query = (name) => name === 'coverage.svg' && x && y ?
      '?x=' + encodeURIComponent(x) + '&y=' + encodeURIComponent(y) : '';
  const nodes = await Promise.all(names.map(async (name) => {
    const holder = el('div', { class: 'plot', 'data-plot': name });
    try {
      const text = await (await request(base + encodeURIComponent(name) + query(name))).text();
      const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
      const svg = doc.documentElement;
      if (svg.nodeName !== 'svg') throw new Error('not an SVG document');
      holder.append(document.importNode(svg, true));
    } catch (e) {
      holder.append(el('p', { class: 'error' }, name + ': ' + e.message));
    }
    return holder;
  }));
  if (generation === state.plotGeneration) box.replaceChildren(...nodes);
}

function defaultQuery(stats) {
  const query = { state: {}, task: { velocity_x: 100 }, k: 5 };
  const top = stats.top_contexts[0];
  if (top) query.state = top.values;
  return JSON.stringify(query, null, 1);
}

async function refresh() {
  if (state.refreshing) return;
  state.refreshing = true;
  try {
    const list = (await getJson('/v1/casebases')).casebases;
    if (!state.casebase && list.length) state.casebase = list[0].name;
    renderCaseBases(list);
    const signature = JSON.stringify(list) + '|' + state.casebase;
    if (signature !== state.signature && state.casebase) {
      const stats = await getJson('/v1/casebases/' + encodeURIComponent(state.casebase) + '/stats');
      state.stats = stats;
      renderStats(stats);
      await renderPlots(stats);
      const body = document.getElementById('query-body');
      if (!body.value) body.value = defaultQuery(stats);
      state.signature = signature;
    }
    setStatus('updated ' + new Date().toLocaleTimeString(), false);
    document.body.setAttribute('data-loaded', 'true');
    if (state.autoSubmit && !state.submitted) {
      state.submitted = true;
      document.getElementById('query-form').requestSubmit();
    }
  } catch (e) {
    setStatus('cannot read the library: ' + e.message, true);
  } finally {
    state.refreshing = false;
  }
}

function renderAnswer(answer) {
  const box = document.getElementById('answer');
  box.replaceChildren();
  if (!answer.choice) {
    box.append(el('p', { class: 'choice' }, 'no choice: ' + (answer.reason || '')));
  } else {
    box.append(el('p', { class: 'choice', id: 'answer-choice' },
                  'choice: ' + (answer.choice.configuration ?? '(averaged parameters)') +
                  ', similarity ' + fmt(answer.similarity)));
  }
  const table = el('table', { id: 'candidates' });
  fillTable(table, ['candidate', 'similarity', 'state', 'task', 'setup', 'n', 'failures'],
            (answer.candidates || []).map((c) => ({
              attrs: { class: 'candidate' },
              cells: [c.configuration, fmt(c.similarity), fmt(c.state_similarity),
                      fmt(c.task_similarity), c.evaluation.setup, fmt(c.evaluation.n),
                      fmt(c.evaluation.failures)] })));
  box.append(el('h3', {}, 'Candidates'), table);
  if ((answer.rejected || []).length) {
    box.append(el('h3', {}, 'Rejected'),
               el('ul', {}, ...answer.rejected.map((r) => el('li', {}, r.configuration + ': ' +
                                                                    r.reason))));
  }
  box.setAttribute('data-state', 'done');
}

async function sendQuery(event) {
  event.preventDefault();
  const box = document.getElementById('answer');
  const casebase = document.getElementById('query-casebase').value;
  box.setAttribute('data-state', 'pending');
  try {
    const response = await request('/v1/casebases/' + encodeURIComponent(casebase) + '/query', {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: document.getElementById('query-body').value });
    renderAnswer(await response.json());
  } catch (e) {
    box.replaceChildren(el('p', { class: 'error' }, 'query failed: ' + e.message));
    box.setAttribute('data-state', 'error');
  }
}

function start() {
  const params = new URLSearchParams(location.search);
  const hash = new URLSearchParams(location.hash.slice(1));
  state.token = hash.get('token') || '';
  document.getElementById('token').value = state.token;
  state.casebase = params.get('casebase') || '';
  if (params.get('query')) document.getElementById('query-body').value = params.get('query');
  state.autoSubmit = params.get('submit') === '1';
  document.getElementById('token-form').addEventListener('submit', (event) => {
    event.preventDefault();
    state.token = document.getElementById('token').value;
    state.signature = '';
    refresh();
  });
  document.getElementById('query-form').addEventListener('submit', sendQuery);
  for (const id of ['heatmap-x', 'heatmap-y']) {
    document.getElementById(id).addEventListener('change', () => {
      if (state.stats) renderPlots(state.stats);
    });
  }
  document.getElementById('heatmap-form').addEventListener('submit', (e) => e.preventDefault());
  refresh();
  setInterval(refresh, POLL_MS);
}

document.addEventListener('DOMContentLoaded', start);
