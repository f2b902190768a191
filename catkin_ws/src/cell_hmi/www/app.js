// The cell's HMI: the in-process view live from the cell (Server-Sent Events of the HMI node's
// LiveState), the after-process view from the database, the users (supervisor). No framework and
// no build step: the page is what the node serves.
'use strict';

const $ = (id) => document.getElementById(id);
const hmi = { csrf: null, role: null, user: null, parts: {}, messages: [], alarms: [], events: null,
              latencies: [], sessionId: 0, qaSa: null };
window.hmi = hmi;  // the browser tests read hmi.latencies (ms, ROS message in to page updated)

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = String(text);
  if (cls) e.className = cls;
  return e;
}
function wrapTd(node) { const td = el('td'); td.appendChild(node); return td; }
function fmt(v, digits = 2) {
  if (v === null || v === undefined) return '-';
  if (v === 'inf') return '∞';
  return typeof v === 'number' ? v.toFixed(digits) : String(v);
}
function time(ms) { return new Date(ms).toLocaleTimeString(); }

async function api(method, path, body) {
  const headers = {};
  if (method !== 'GET') { headers['X-CSRF-Token'] = hmi.csrf || ''; headers['Content-Type'] = 'application/json'; }
  const res = await fetch('/api/' + path, { method, headers, credentials: 'same-origin',
                                            body: body === undefined ? undefined : JSON.stringify(body) });
  let data = {};
  const type = res.headers.get('Content-Type') || '';
  if (type.includes('application/json')) data = await res.json();
  return { ok: res.ok, status: res.status, data };
}

function answer(id, result, okText) {
  const p = $(id);
  p.classList.toggle('refused', !result.ok);
  p.textContent = result.ok ? (okText || result.data.message || 'done')
                            : (result.data.error || result.data.reason || ('refused (' + result.status + ')'));
}

// ---- login -------------------------------------------------------------------------------
async function loggedIn(me) {
  hmi.csrf = me.csrf; hmi.role = me.role; hmi.user = me.user;
  $('user-name').textContent = me.user; $('user-role').textContent = me.role;
  $('login-view').hidden = true; $('tabs').hidden = false; $('who').hidden = false;
  for (const e of document.querySelectorAll('.supervisor-only')) e.hidden = me.role !== 'supervisor';
  show('inprocess');
  await loadStrategies();
  connect();
}

// The strategies: the shipped ones, then the uploaded ones; and those the database recorded.
async function loadStrategies(select) {
  const s = await api('GET', 'strategies');
  const option = (value, text) => { const o = el('option', text); o.value = value; return o; };
  $('strategy').replaceChildren(...(s.data.strategies || []).map((n) => option(n, n)));
  if (select) $('strategy').value = select;
  $('upload-panel').hidden = !s.data.uploads;
  $('recorded').replaceChildren(...(s.data.recorded || []).map((r) =>
    option(r.id, '#' + r.id + ' ' + r.name + ' (' + new Date(r.created_s * 1000).toLocaleDateString() + ', ' + r.modules + ' modules)')));
}
function uploaded(r) {
  const p = $('upload-answer');
  p.classList.toggle('refused', !r.ok);
  p.textContent = r.ok ? 'stored as ' + r.data.name + ': ' + r.data.summary +
                         (r.data.warnings.length ? ' · warnings: ' + r.data.warnings.join('; ') : '')
                       : 'refused, nothing stored: ' + (r.data.error || ('(' + r.status + ')'));
  if (r.ok) loadStrategies(r.data.name);
}
$('upload-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const file = async (f) => ({ name: f.name, text: await f.text() });
  const strategy = $('upload-strategy').files[0];
  $('upload-answer').textContent = 'checking…';
  uploaded(await api('POST', 'strategies/upload', {
    strategy: await file(strategy), modules: await Promise.all([...$('upload-modules').files].map(file)) }));
});
$('from-database').addEventListener('click', async () => {
  $('upload-answer').textContent = 'checking…';
  uploaded(await api('POST', 'strategies/from_database', { id: Number($('recorded').value) }));
});

$('login-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const r = await api('POST', 'login', { user: $('login-user').value, password: $('login-password').value });
  $('login-password').value = '';
  if (!r.ok) { $('login-error').textContent = r.data.error || ('login failed (' + r.status + ')'); return; }
  $('login-error').textContent = '';
  loggedIn(r.data);
});
$('logout').addEventListener('click', async () => {
  await api('POST', 'logout');
  if (hmi.events) hmi.events.close();
  location.reload();
});

function show(view) {
  for (const v of document.querySelectorAll('.view')) v.hidden = v.id !== view;
  for (const t of document.querySelectorAll('.tab')) t.classList.toggle('active', t.dataset.view === view);
  if (view === 'afterprocess') loadSessions();
  if (view === 'users') loadUsers();
}
for (const t of document.querySelectorAll('.tab')) t.addEventListener('click', () => show(t.dataset.view));

// ---- live state --------------------------------------------------------------------------
function connect() {
  const es = new EventSource('/api/events');
  hmi.events = es;
  es.onopen = () => { $('link').textContent = 'live'; $('link').classList.remove('down'); };
  es.onerror = () => { $('link').textContent = 'connection lost: the values shown are old'; $('link').classList.add('down'); };
  es.onmessage = (ev) => apply(JSON.parse(ev.data));
}

function apply(changes) {
  const received = [];
  for (const [name, part] of Object.entries(changes.parts || {})) {
    hmi.parts[name] = part.value;
    received.push(part.received_ms);
    render(name, part.value);
  }
  if (changes.messages && changes.messages.length) {
    hmi.messages = hmi.messages.concat(changes.messages).slice(-200);
    renderLog();
    // The last contactless command the safety manager took or refused (its event "command '...'").
    const command = hmi.messages.slice().reverse().find((m) => m.source === 'safety manager' && /^command '/.test(m.text));
    if (command) $('last-command').textContent = command.text + ' (' + time(command.received_ms) + ')';
  }
  if (changes.alarms) { hmi.alarms = changes.alarms; renderAlarms(); }
  // Updated on the screen at the next frame: that is when the operator can see it.
  if (received.length) requestAnimationFrame(() => {
    const now = Date.now();
    for (const t of received) if (t > 0) hmi.latencies.push(now - t);
    if (hmi.latencies.length > 20000) hmi.latencies.splice(0, 10000);
  });
}

function render(name, v) {
  if (name === 'session') renderSession(v);
  else if (name === 'safety') renderSafety(v);
  else if (name === 'distance') renderDistance(v);
  else if (name === 'io') renderIo(v);
  else if (name === 'scanners') renderScanners(v);
  else if (name === 'gestures') $('gesture-state').textContent = v.state || '-';
}

function renderSession(s) {
  hmi.sessionId = s.session_id;
  $('session-id').textContent = s.session_id || '-';
  $('session-state').textContent = s.state;
  $('session-reason').textContent = s.reason ? '(' + s.reason + ')' : '';
  const pct = Math.round(100 * (s.progress || 0));
  $('session-progress').textContent = pct;
  $('session-progress-bar').style.width = pct + '%';
  $('session-part').textContent = s.part || '-';
  $('session-sa').textContent = s.last_sa_um ? fmt(s.last_sa_um, 3) : '-';
  $('session-target').textContent = s.target_sa_um ? fmt(s.target_sa_um, 3) : '-';
  const rows = (s.steps || []).map((st, i) => {
    const tr = el('tr', null, i === s.current ? 'current' : '');
    for (const [text, cls] of [[i], [st.id], [st.phase], [st.tool || '-'], [st.state, 'state-' + st.state], [st.stage],
                               [st.reason], [Math.round(100 * st.progress) + ' %']])
      tr.appendChild(el('td', text, cls));
    return tr;
  });
  $('step-rows').replaceChildren(...rows);
  // The parameters of the chosen step (the current one unless the operator picked another).
  const sel = $('param-step');
  const chosen = sel.value;
  const options = [el('option', 'the current one' + (s.current >= 0 ? ' (' + s.current + ', ' + s.steps[s.current].id + ')' : ''))];
  options[0].value = '';
  (s.steps || []).forEach((st, i) => { const o = el('option', i + ' ' + st.id + ' (' + st.phase + ')'); o.value = String(i); options.push(o); });
  const stepsSig = JSON.stringify([s.current, (s.steps || []).map((st) => st.id)]);
  if (stepsSig !== hmi.stepsSig && document.activeElement !== sel) { sel.replaceChildren(...options); sel.value = chosen; hmi.stepsSig = stepsSig; }
  const index = sel.value === '' ? s.current : Number(sel.value);
  const step = index >= 0 && index < (s.steps || []).length ? s.steps[index] : null;
  hmi.paramIndex = index;
  // Rebuilt only when what it shows changes (not at every session update): an edit in progress
  // and the operator's click stay where they are.
  const focused = document.activeElement && document.activeElement.dataset && document.activeElement.dataset.param;
  const paramSig = JSON.stringify([index, step ? step.parameters : null, hmi.role]);
  if (!focused && paramSig !== hmi.paramSig) {
    hmi.paramSig = paramSig;
    $('param-rows').replaceChildren(...(step ? step.parameters : []).map((p) => {
      const tr = el('tr');
      tr.appendChild(el('td', p.name));
      const input = el('input'); input.type = 'number'; input.step = 'any'; input.value = p.value; input.dataset.param = p.name;
      const editable = p.editable || hmi.role === 'supervisor';
      input.disabled = !editable;
      tr.appendChild(wrapTd(input));
      tr.appendChild(el('td', fmt(p.min) + ' … ' + fmt(p.max) + (p.editable ? '' : ' (fixed)')));
      const b = el('button', 'Set'); b.disabled = !editable;
      b.addEventListener('click', async () => {
        const r = await api('POST', 'session/parameter', { step: index, name: p.name, value: Number(input.value) });
        answer('param-answer', r, p.name + ' set to ' + input.value);
      });
      tr.appendChild(wrapTd(b));
      return tr;
    }));
  }
  if (s.session_id && s.last_sa_um !== hmi.qaSa) { hmi.qaSa = s.last_sa_um; loadLiveQa(s.session_id); }
}

function renderSafety(v) {
  $('safety-state').textContent = v.state;
  $('safety-state').className = /STOP/.test(v.state) ? 'abnormal' : '';
  $('safety-rule').textContent = v.rule;
  $('safety-phase').textContent = v.phase;
  $('safety-reasons').replaceChildren(...(v.reasons || []).map((r) => el('li', r)));
  $('safety-reset').hidden = !v.reset_needed;
  $('communication').textContent = v.communication_active ? 'active' : 'inactive';
}

function renderDistance(v) {
  $('distance').textContent = fmt(v.distance_m);
  $('distance-camera').textContent = v.camera || '-';
  $('distance-valid').textContent = v.valid ? '' : 'NOT VALID: ' + (v.reasons || []).join('; ');
  $('distance-valid').className = v.valid ? '' : 'abnormal';
  $('distance-cameras').replaceChildren(...(v.cameras || []).map((c) =>
    el('li', c.name + ': ' + fmt(c.distance_m) + ' m' + (c.used ? '' : ' (not used)'), c.used ? '' : 'abnormal')));
}

function renderIo(v) {
  $('doors').replaceChildren(...(v.doors || []).map((d) => el('li', d.name + ': ' + (d.closed ? 'closed' : 'OPEN'), d.closed ? '' : 'door-open')));
  $('tools').replaceChildren(...(v.tools || []).map((t) =>
    el('li', t.name + ': ' + (t.mounted ? 'on the robot' : t.parked ? 'in the warehouse' : 'MISSING'), t.mounted || t.parked ? '' : 'abnormal')));
}

function renderScanners(v) {
  $('persons').textContent = v.persons_in_cabin;
  $('scanner-state').textContent = v.ok ? '' : 'FAULT: ' + (v.reasons || []).join('; ');
  $('scanner-state').className = v.ok ? '' : 'abnormal';
  $('person-list').replaceChildren(...(v.persons || []).map((p) =>
    el('li', 'person ' + p.id + ' at (' + fmt(p.x_m) + ', ' + fmt(p.y_m) + ') m, ' + fmt(p.robot_distance_m) + ' m from the robot' +
             (p.in_protective_zone ? ' IN THE PROTECTIVE ZONE' : ''), p.in_protective_zone ? 'abnormal' : '')));
}

function renderLog() {
  const rows = hmi.messages.slice().reverse().slice(0, 100).map((m) => {
    const tr = el('tr');
    tr.appendChild(el('td', time(m.received_ms)));
    tr.appendChild(el('td', m.severity, 'sev-' + m.severity));
    tr.appendChild(el('td', m.source));
    tr.appendChild(el('td', m.text));
    return tr;
  });
  $('log-rows').replaceChildren(...rows);
}

function renderAlarms() {
  const rows = hmi.alarms.map((a) => {
    const tr = el('tr', null, 'prio-' + a.priority + (a.acknowledged ? '' : ' unacked') + (a.active ? '' : ' cleared'));
    tr.appendChild(el('td', ['', 'critical', 'high', 'medium', 'low'][a.priority]));
    tr.appendChild(el('td', time(a.raised_ms)));
    tr.appendChild(el('td', a.text + (a.active ? '' : ' (cleared)')));
    tr.appendChild(el('td', a.acknowledged ? 'acknowledged by ' + a.acknowledged_by : ''));
    const b = el('button', 'Acknowledge'); b.hidden = a.acknowledged; b.dataset.alarm = a.key;
    b.addEventListener('click', () => api('POST', 'alarms/ack', { key: a.key }));
    tr.appendChild(wrapTd(b));
    return tr;
  });
  $('alarm-rows').replaceChildren(...rows);
  $('no-alarms').hidden = rows.length > 0;
}

$('param-step').addEventListener('change', () => { if (hmi.parts.session) renderSession(hmi.parts.session); });

// ---- commands ----------------------------------------------------------------------------
$('modality').addEventListener('change', () => { $('single-steps-label').hidden = $('modality').value !== 'single'; });
$('load').addEventListener('click', async () => {
  const body = { strategy: $('strategy').value, modality: $('modality').value };
  if (body.modality === 'single')
    body.steps = $('single-steps').value.split(',').map((x) => x.trim()).filter((x) => x !== '').map(Number);
  const loaded = await api('POST', 'session/load', body);
  answer('session-answer', loaded, 'loaded');
  if (loaded.ok) loadStrategies(body.strategy);  // the database has recorded it: offered as recorded too
});
for (const b of document.querySelectorAll('button[data-command]'))
  b.addEventListener('click', async () => {
    $('session-answer').textContent = b.textContent + '…';
    $('session-answer').classList.remove('refused');
    answer('session-answer', await api('POST', 'session/' + b.dataset.command), b.textContent + ': done');
  });
// Start, reset and enter: requests to the safety manager, whose answer (and reason) is shown.
for (const b of document.querySelectorAll('button[data-safety]'))
  b.addEventListener('click', async () => {
    const what = b.dataset.safety;
    $('safety-answer').textContent = 'asking the safety manager…';
    $('safety-answer').classList.remove('refused');
    const r = await api('POST', 'safety/' + what);
    answer('safety-answer', r, (r.ok && r.data.reason) || what + ' accepted');  // the manager's words: "enter accepted: speed limit on"
    if (!r.ok && r.data.reason !== undefined) $('safety-answer').textContent = what + ' refused: ' + r.data.reason;
  });

// ---- QA maps -----------------------------------------------------------------------------
// A QA map: the patches coloured by verdict, row 0 (the part's y = min) at the bottom, as the
// part lies in the cell. Options: region {r0, r1, c0, c1} (only those patches), before (another
// measurement of the same grid: each patch shows before → after), onPick(patch, shift).
function drawQa(container, m, opt = {}) {
  const c = $(container);
  if (!m) { c.replaceChildren(); return; }
  const g = opt.region || { r0: 0, r1: m.rows - 1, c0: 0, c1: m.cols - 1 };
  const before = opt.before && opt.before.rows === m.rows && opt.before.cols === m.cols ? opt.before : null;
  const at = (mm, p) => mm.patches.find((q) => q.row === p.row && q.col === p.col);
  c.style.gridTemplateColumns = 'repeat(' + (g.c1 - g.c0 + 1) + ', 1fr)';
  c.classList.toggle('zoomed', !!opt.region);
  const cells = m.patches.filter((p) => p.row >= g.r0 && p.row <= g.r1 && p.col >= g.c0 && p.col <= g.c1)
    .sort((a, b) => (b.row - a.row) || (a.col - b.col)).map((p) => {
      const b = before ? at(before, p) : null;
      const d = el('div', b ? fmt(b.sa_um, 3) + '→' + fmt(p.sa_um, 3) : fmt(p.sa_um, 3), p.verdict ? 'v-' + p.verdict : '');
      d.dataset.row = p.row; d.dataset.col = p.col;
      d.title = 'row ' + p.row + ', col ' + p.col + ' (x ' + fmt(p.x_m, 3) + ', y ' + fmt(p.y_m, 3) + ' m), zone ' + p.zone + ': Sa ' +
                (b ? fmt(b.sa_um, 3) + ' → ' : '') + fmt(p.sa_um, 3) + ' µm' + (p.verdict ? ', ' + p.verdict : '');
      if (opt.onPick) d.addEventListener('click', (ev) => opt.onPick(p, ev.shiftKey));
      return d;
    });
  c.replaceChildren(...cells);
}
async function loadLiveQa(id) {
  const r = await api('GET', 'sessions/' + id);
  if (!r.ok || !r.data.qa.length) return;
  const m = r.data.qa[r.data.qa.length - 1];
  drawQa('qa-live', m);
  $('qa-live-caption').textContent = 'step ' + m.step_index + ' (' + m.step + '): mean Sa ' + fmt(m.mean_sa_um, 3) + ' µm';
}

// ---- after process -----------------------------------------------------------------------
async function loadSessions() {
  const r = await api('GET', 'sessions');
  $('session-rows').replaceChildren(...(r.data.sessions || []).map((s) => {
    const tr = el('tr');
    const a = el('a', s.id); a.href = '#'; a.dataset.session = s.id;
    a.addEventListener('click', (ev) => { ev.preventDefault(); loadSummary(s.id); });
    tr.appendChild(wrapTd(a));
    for (const t of [s.part, s.strategy, s.state, s.user, new Date(s.started_s * 1000).toLocaleString(), s.step_runs,
                     fmt(s.last_mean_sa_um, 3)])
      tr.appendChild(el('td', t));
    return tr;
  }));
}
async function loadSummary(id) {
  hmi.summaryId = id;
  const r = await api('GET', 'sessions/' + id);
  if (!r.ok || hmi.summaryId !== id) return;
  const s = r.data;
  $('summary').hidden = false;
  $('summary-id').textContent = s.id; $('summary-part').textContent = s.part.name + ', ' + s.part.material;
  $('summary-state').textContent = s.state; $('summary-strategy').textContent = s.strategy || '-';
  $('summary-modality').textContent = s.modality; $('summary-user').textContent = s.user || '-';
  $('summary-times').textContent = new Date(s.started_s * 1000).toLocaleString() + (s.ended_s ? ' to ' + new Date(s.ended_s * 1000).toLocaleString() : ' (unfinished)');
  $('summary-csv').href = '/api/sessions/' + s.id + '/qa.csv';
  $('summary-x3p').href = '/api/sessions/' + s.id + '/qa.x3p';
  $('summary-x3p').hidden = s.qa.length === 0;
  $('summary-report').href = '/api/sessions/' + s.id + '/report.html';
  $('summary-steps').replaceChildren(...s.steps.map((st) => {
    const tr = el('tr');
    const params = Object.entries(st.parameters).map(([k, v]) => k + '=' + v).join(', ');
    for (const t of [st.index, st.step + (st.intervention ? ' (intervention)' : ''), st.phase, st.tool, st.state,
                     st.ended_s ? fmt(st.ended_s - st.started_s, 1) : '-', params,
                     st.phase === 'QA' ? 'measured ' + fmt(st.qa_mean_sa_um, 3) : fmt(st.sa_before_um, 3) + ' → ' + fmt(st.sa_after_um, 3),
                     st.message || st.reason])
      tr.appendChild(el('td', t, t === 'failed' ? 'state-failed' : ''));
    return tr;
  }));
  // The QA map: one measurement, optionally against another (before/after), zoomed to a region.
  const label = (m) => 'step ' + m.step_index + ' (' + m.step + '): mean Sa ' + fmt(m.mean_sa_um, 3);
  $('summary-qa-select').replaceChildren(...s.qa.map((m, i) => { const o = el('option', label(m)); o.value = i; return o; }));
  $('summary-qa-select').value = s.qa.length ? String(s.qa.length - 1) : '';
  const none = el('option', 'nothing'); none.value = '';
  $('summary-qa-compare').replaceChildren(none, ...s.qa.map((m, i) => { const o = el('option', label(m)); o.value = i; return o; }));
  $('summary-qa-compare').value = s.qa.length > 1 ? '0' : '';
  hmi.qaView = { s, region: null, anchor: null };
  // Another measurement may have another grid: the zoom starts again from the whole area.
  $('summary-qa-select').onchange = () => { hmi.qaView.region = null; hmi.qaView.anchor = null; drawSummaryQa(); };
  $('summary-qa-compare').onchange = drawSummaryQa;
  $('qa-whole').onclick = () => { hmi.qaView.region = null; hmi.qaView.anchor = null; drawSummaryQa(); };
  drawSummaryQa();
  loadSuggestion(s.id);
  $('summary-messages').replaceChildren(...s.messages.map((m) => {
    const tr = el('tr');
    for (const [t, c] of [[new Date(m.time_s * 1000).toLocaleTimeString()], [m.severity, 'sev-' + m.severity], [m.source], [m.text]])
      tr.appendChild(el('td', t, c));
    return tr;
  }));
}

function drawSummaryQa() {
  const v = hmi.qaView;
  const m = v.s.qa[Number($('summary-qa-select').value)];
  const cmp = $('summary-qa-compare').value;
  const before = cmp === '' || !m ? null : v.s.qa[Number(cmp)];
  const pick = (p, shift) => {
    if (shift && v.anchor) {
      v.region = { r0: Math.min(v.anchor.row, p.row), r1: Math.max(v.anchor.row, p.row),
                   c0: Math.min(v.anchor.col, p.col), c1: Math.max(v.anchor.col, p.col) };
      v.anchor = null;
    } else v.anchor = { row: p.row, col: p.col };
    drawSummaryQa();
  };
  drawQa('summary-qa', m, { region: v.region, before: before && before !== m ? before : null, onPick: pick });
  $('qa-whole').hidden = !v.region;
  if (!m) { $('qa-region').textContent = 'no QA measurement in this session'; }
  else if (v.region) {
    const g = v.region, half = m.patch_size_m / 2;
    const inside = m.patches.filter((p) => p.row >= g.r0 && p.row <= g.r1 && p.col >= g.c0 && p.col <= g.c1);
    if (!inside.length) { v.region = null; return drawSummaryQa(); }
    const xs = inside.map((p) => p.x_m), ys = inside.map((p) => p.y_m);
    $('qa-region').textContent = 'zoomed: rows ' + g.r0 + '–' + g.r1 + ', cols ' + g.c0 + '–' + g.c1 + ' of ' + m.rows + ' × ' + m.cols +
      ' (x ' + fmt(Math.min(...xs) - half, 3) + '–' + fmt(Math.max(...xs) + half, 3) + ' m, y ' + fmt(Math.min(...ys) - half, 3) + '–' +
      fmt(Math.max(...ys) + half, 3) + ' m), ' + inside.length + ' patches, mean Sa ' +
      fmt(inside.reduce((a, p) => a + p.sa_um, 0) / inside.length, 3) + ' µm';
  } else $('qa-region').textContent = v.anchor ? 'from row ' + v.anchor.row + ', col ' + v.anchor.col + ': shift-click the opposite corner' : '';
  // The verdict per zone, and with a comparison each zone's mean before → after.
  $('summary-judged').textContent = m && m.judged_at ? '(' + m.judged_at + ')' : '';
  $('summary-verdict').textContent = m ? (m.verdict || m.zones_error || '-') : '-';
  $('summary-verdict').className = m && m.verdict ? 'v-' + m.verdict : '';
  $('zone-compare-head').hidden = !before || before === m;
  const zoneOf = (mm, z) => (mm && mm.zones || []).find((x) => x.zone === z);
  $('summary-zone-rows').replaceChildren(...((m && m.zones) || []).map((z) => {
    const tr = el('tr', undefined, 'v-' + z.verdict);
    for (const t of [z.zone, z.patches, fmt(z.mean_sa_um, 3), fmt(z.max_sa_um, 3),
                     fmt(z.target_sa_um, 3) + ' / ' + fmt(z.warn_sa_um, 3) + ' / ' + fmt(z.fail_sa_um, 3)])
      tr.appendChild(el('td', t));
    tr.appendChild(el('td', z.verdict, 'verdict'));
    if (before && before !== m) {
      const b = zoneOf(before, z.zone);
      const change = b && b.mean_sa_um > 0 && typeof z.mean_sa_um === 'number'
        ? ' (' + fmt(100 * (z.mean_sa_um - b.mean_sa_um) / b.mean_sa_um, 0) + ' %)' : '';
      tr.appendChild(el('td', (b ? fmt(b.mean_sa_um, 3) : '-') + ' → ' + fmt(z.mean_sa_um, 3) + change));
    }
    return tr;
  }));
}

async function loadSuggestion(id) {
  const r = await api('GET', 'sessions/' + id + '/suggestion');
  if (hmi.summaryId !== id) return;  // an answer for a session no longer shown
  $('suggestion-rows').replaceChildren(); $('evidence-rows').replaceChildren();
  if (!r.ok) { $('suggestion-query').textContent = r.data.error || ('no suggestion (' + r.status + ')'); return; }
  const q = r.data.query;
  $('suggestion-query').textContent = 'For the next ' + q.part + ' (' + q.material + ', ' + fmt(q.size_x_m, 3) + ' × ' + fmt(q.size_y_m, 3) +
    ' m) starting at Sa ' + fmt(q.current_sa_um, 3) + ' µm (' + q.current_from + '), to reach ' + fmt(q.target_sa_um, 3) + ' µm (' +
    q.target_from + ')' + (r.data.without.length ? '; no past run reached it for ' + r.data.without.join(', ') : '') + '.';
  const size = (e) => fmt(e.size_x_m, 2) + ' × ' + fmt(e.size_y_m, 2);
  $('suggestion-rows').replaceChildren(...r.data.suggestions.map((g) => {
    const tr = el('tr');
    for (const t of [g.phase, Object.entries(g.parameters).map(([k, v]) => k + '=' + v).join(', '),
                     'session ' + g.session_id + ', run ' + g.step_run_id, fmt(g.sa_before_um, 3) + ' → ' + fmt(g.sa_after_um, 3),
                     fmt(g.distance, 3)])
      tr.appendChild(el('td', t));
    return tr;
  }));
  $('evidence-rows').replaceChildren(...r.data.suggestions.flatMap((g) => g.evidence.map((e) => {
    const tr = el('tr');
    for (const t of [g.phase, e.session_id, e.part, e.material, size(e), fmt(e.sa_before_um, 3) + ' → ' + fmt(e.sa_after_um, 3),
                     fmt(e.distance, 3) + ' (material ' + fmt(e.terms.material, 0) + ', size ' + fmt(e.terms.geometry, 3) +
                     ', start ' + fmt(e.terms.sa_before, 3) + ', below target ' + fmt(e.terms.sa_after, 3) + ')'])
      tr.appendChild(el('td', t));
    return tr;
  })));
}

// ---- users -------------------------------------------------------------------------------
async function loadUsers() {
  const r = await api('GET', 'users');
  $('user-rows').replaceChildren(...(r.data.users || []).map((u) => { const tr = el('tr'); tr.appendChild(el('td', u.name)); tr.appendChild(el('td', u.role)); return tr; }));
}
$('user-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const r = await api('POST', 'users', { name: $('new-user').value, role: $('new-role').value, password: $('new-password').value });
  $('new-password').value = '';
  answer('user-answer', r, 'added');
  loadUsers();
});

// ---- start -------------------------------------------------------------------------------
(async () => {
  const me = await api('GET', 'me');
  if (me.ok) loggedIn(me.data);
})();
