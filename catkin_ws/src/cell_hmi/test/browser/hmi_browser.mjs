// The HMI in a real browser (Debian's chromium driven by playwright-core), against a running
// simulated cell with the polishing process (test/hmi_browser.test starts it; so does
// `./cell hmi-screenshots`). As an operator would: log in (a wrong password first), load and start
// the shipped strategy, watch the progress, change a parameter (and one outside its limits),
// intervene, ask the safety manager for a reset while the operator is inside (refused, with its
// reason on the page), confirm once the cabin is empty, open the after-process view and download
// the session's QA CSV. Prints each step, the latency from a ROS message's arrival at the HMI to
// the page updated (median, p95, from window.hmi.latencies), and writes figures and screenshots.
//
//   node hmi_browser.mjs URL OUT_DIR            (env HMI_SUPERVISOR_PASSWORD: the first supervisor's)
// Exit code 0 when every check passed; the first failed check ends the run with its reason.
import { chromium, request } from 'playwright-core';
import fs from 'node:fs';
import path from 'node:path';

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) { console.error('usage: node hmi_browser.mjs URL OUT_DIR'); process.exit(2); }
fs.mkdirSync(outDir, { recursive: true });
const supervisorPassword = process.env.HMI_SUPERVISOR_PASSWORD;
const waitForQa = process.env.HMI_WAIT_FOR_QA === '1';  // screenshots: wait for the first QA results
const t0 = Date.now();
const log = (...a) => console.log(`[hmi_browser ${((Date.now() - t0) / 1000).toFixed(1)} s]`, ...a);
function check(cond, what) { if (!cond) throw new Error('check failed: ' + what); log('ok:', what); }

// The browser runs at the lowest priority beside a busy cell: its start and its actions get more
// time than Playwright's 30 s defaults.
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync'],
  timeout: 120000,
}).catch((e) => { console.error('[hmi_browser] FAILED: Chromium did not start:', e.message.split('\n').slice(0, 4).join(' / ')); process.exit(1); });
// Chromium's start on the cell's 2 cores can stall the sensors past their age limits (seen: scans
// and joint states 0.22 s old), and the safety manager stops the cell, which is right. So the
// steps begin once the cell has run at full speed for 5 s on end after the browser started; an
// emergency stop on the way is reset and the cell started again through the HMI, as the
// operator would, and said in the log. Through the API with a login of its own (the page's
// cookie jar stays empty: its first check is the login form).
async function settle() {
  const api = await request.newContext({ baseURL: url });
  const login = await api.post('/api/login', { data: { user: 'supervisor', password: supervisorPassword } });
  if (!login.ok()) throw new Error('settle: the supervisor cannot log in: ' + login.status());
  const csrf = (await login.json()).csrf;
  const ask = async (what) => {
    const r = await api.post('/api/safety/' + what, { data: {}, headers: { 'X-CSRF-Token': csrf } });
    log('the cell stopped during the browser\'s start: ' + what + ' -> ' + JSON.stringify(await r.json()));
  };
  let steadySince = null, recoveries = 0, state = null;
  for (const until = Date.now() + 120000; Date.now() < until;) {
    const parts = (await (await api.get('/api/state')).json()).parts;
    state = parts.safety ? parts.safety.value.state : null;
    if (state === 'EMERGENCY_STOP' && recoveries < 3) {
      recoveries += 1;
      await new Promise((r) => setTimeout(r, 1500));  // the stop is held for min_stop_s
      await ask('reset');
      await ask('start');
      steadySince = null;
      continue;
    }
    steadySince = state === 'FULL_SPEED' ? (steadySince || Date.now()) : null;
    if (steadySince && Date.now() - steadySince >= 5000) {
      await api.post('/api/logout', { data: {}, headers: { 'X-CSRF-Token': csrf } });
      await api.dispose();
      log('the cell at full speed for 5 s: the steps begin');
      return;
    }
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error('settle: the cell did not run at full speed for 5 s within 120 s (it is ' + state + ')');
}

let failed = false;
const pageErrors = [];
let page = null;
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1100 }, acceptDownloads: true });
  page = await context.newPage();
  page.setDefaultTimeout(60000);
  page.on('pageerror', (e) => { log('page error:', e.message); pageErrors.push(e.message); failed = true; });
  const text = (sel) => page.locator(sel).innerText();
  const waitText = async (sel, re, timeout, what) => {
    await page.waitForFunction(([s, r]) => new RegExp(r).test(document.querySelector(s)?.innerText || ''), [sel, re.source],
                               { timeout, polling: 100 });
    log('ok:', what, '->', (await text(sel)).slice(0, 120));
  };

  await settle();
  await page.goto(url);

  // The first supervisor (made by the HMI on its first start) adds an operator, through the API.
  check(await page.locator('#login-form').isVisible(), 'the login form, nothing else, before a login');
  check(await page.locator('#inprocess').isHidden(), 'the in-process view hidden before a login');
  await page.fill('#login-user', 'supervisor');
  await page.fill('#login-password', 'not-the-password');
  await page.click('#login-button');
  await waitText('#login-error', /wrong user name or password/, 10000, 'a wrong password is refused');
  await page.fill('#login-user', 'supervisor');
  await page.fill('#login-password', supervisorPassword);
  await page.click('#login-button');
  await waitText('#user-role', /supervisor/, 10000, 'the supervisor is logged in');
  // The supervisor uploads the shipped strategy with its modules, as CAM hands them over: first
  // with a broken module (refused, saying where, nothing stored), then as it is (stored, offered).
  const processDir = path.join(path.dirname(new URL(import.meta.url).pathname), '../../../cell_process');
  const strategyFile = path.join(processDir, 'strategies/mould_insert_A.yaml');
  const moduleFiles = ['qa_scan.mod', 'af_pass.mod', 'fp_pass.mod', 'home.mod'].map((m) => path.join(processDir, 'modules/shipped', m));
  const before = await page.locator('#strategy option').allTextContents();
  await page.click('#upload-panel summary');
  await page.setInputFiles('#upload-strategy', strategyFile);
  await page.setInputFiles('#upload-modules', moduleFiles.map((f) => ({
    name: path.basename(f), mimeType: 'text/plain',
    buffer: path.basename(f) === 'af_pass.mod' ? Buffer.from('MODULE af_pass\n  PROC af_pass(\nENDMODULE\n') : fs.readFileSync(f) })));
  await page.click('#upload-form button[type="submit"]');
  await waitText('#upload-answer', /^refused, nothing stored: .*af_pass\.mod:\d+:\d+/, 20000, 'a malformed module is refused, naming its line');
  check(JSON.stringify(await page.locator('#strategy option').allTextContents()) === JSON.stringify(before), 'and nothing was stored');
  await page.setInputFiles('#upload-modules', moduleFiles);
  await page.click('#upload-form button[type="submit"]');
  await waitText('#upload-answer', /^stored as uploaded\/mould_insert_A_standard: 5 steps/, 20000, 'the strategy and its modules are stored');
  await page.waitForFunction(() => document.querySelector('#strategy').value === 'uploaded/mould_insert_A_standard', null, { timeout: 10000 });
  log('ok: and offered');

  await page.click('button[data-view="users"]');
  await page.fill('#new-user', 'anna');
  await page.selectOption('#new-role', 'operator');
  await page.fill('#new-password', 'anna-operator-1');
  await page.click('#user-form button[type="submit"]');
  await waitText('#user-answer', /added/, 10000, 'the supervisor adds the operator anna');
  await page.click('#logout');
  await page.waitForSelector('#login-form', { state: 'visible' });

  // The operator.
  await page.fill('#login-user', 'anna');
  await page.fill('#login-password', 'anna-operator-1');
  await page.click('#login-button');
  await waitText('#user-role', /operator/, 10000, 'the operator anna is logged in');
  check(await page.locator('button[data-view="users"]').isHidden(), 'no user management for an operator');
  await waitText('#link', /live/, 10000, 'the live stream is up');
  await waitText('#safety-state', /[A-Z_]{4,}/, 30000, 'the safety state shown');
  await waitText('#doors', /closed/, 30000, 'the doors shown');
  await waitText('#distance-cameras', /kinect_inner_left/, 30000, 'the distance per camera shown');

  // The operator uploads nothing, but runs the uploaded strategy: load and start it, in cascade.
  check(await page.locator('#upload-form').isHidden(), 'no upload for an operator');
  await page.selectOption('#strategy', 'uploaded/mould_insert_A_standard');
  await page.click('#load');
  await waitText('#session-state', /loaded/, 30000, 'the strategy is loaded');
  const steps = await page.locator('#step-rows tr').count();
  check(steps >= 5, `all ${steps} steps listed`);
  await page.click('button[data-command="start"]');
  await waitText('#session-state', /running/, 60000, 'the session runs');
  await waitText('#step-rows', /running/, 60000, 'a step runs');

  // A parameter of the first AF step (pending): within its limits, then outside them.
  const afIndex = await page.evaluate(() => window.hmi.parts.session.steps.findIndex((s) => s.phase === 'AF'));
  check(afIndex > 0, 'an AF step in the strategy (' + afIndex + ')');
  await page.selectOption('#param-step', String(afIndex));
  const feed = page.locator('#param-rows input[data-param="feed_mm_s"]');
  const feedSet = page.locator('#param-rows tr', { has: page.locator('input[data-param="feed_mm_s"]') }).locator('button');
  await feed.fill('60');
  await feedSet.click();
  await waitText('#param-answer', /feed_mm_s set to 60/, 20000, 'feed_mm_s of the AF step set to 60');
  await page.waitForFunction((i) => window.hmi.parts.session.steps[i].parameters.find((p) => p.name === 'feed_mm_s').value === 60,
                             afIndex, { timeout: 20000 });
  log('ok: the session executor took it (the step shows 60)');
  await feed.fill('500');
  await feedSet.click();
  await waitText('#param-answer', /must be within/, 20000, 'a value outside the limits is refused');
  check((await page.evaluate((i) => window.hmi.parts.session.steps[i].parameters.find((p) => p.name === 'feed_mm_s').value, afIndex)) === 60,
        'and changed nothing');
  const grade = page.locator('#param-rows input[data-param="abrasive_grade"]');
  check(await grade.isDisabled(), 'a parameter the strategy fixes cannot be edited by an operator');

  // Manual intervention: the door opens for the operator, who walks in.
  await page.click('button[data-command="intervene"]');
  await waitText('#session-state', /awaiting_confirm|intervention/, 60000, 'the intervention');
  // The operator asks the safety manager to let a person in (the intervention's phase allows it).
  await page.click('#safety-enter');
  await waitText('#safety-answer', /^enter (accepted: speed limit on|refused: phase [A-Z]+ does not allow a person in the cell)$/, 20000,
                 "the safety manager answers the request to enter");
  await waitText('#doors', /: OPEN/, 60000, 'a door opens for the operator');
  await waitText('#persons', /^[1-9]/, 90000, 'the scanners see the operator inside');
  await page.click('#safety-reset-button');
  await waitText('#safety-answer', /refused: .+/, 20000, "the safety manager refuses a reset and the page says why");
  check(/person/.test(await text('#safety-answer')), 'the reason names the person inside');
  await page.screenshot({ path: path.join(outDir, 'hmi_in_process.png') });
  log('screenshot', path.join(outDir, 'hmi_in_process.png'));

  // Confirm once the cabin is empty (a confirm before is refused by the session executor).
  await page.click('button[data-command="confirm"]');
  await waitText('#session-answer', /^(?!Confirm…$).+/, 20000, 'a confirm while the operator is inside is answered');
  check(await page.locator('#session-answer.refused').count() === 1, 'and refused by the session executor, saying why');
  await waitText('#persons', /^0/, 120000, 'the scanners see the cabin empty');
  // The session executor takes the confirm once it sees the cabin empty too: ask again, as an
  // operator would, every 2 s.
  for (const until = Date.now() + 180000; Date.now() < until && /awaiting_confirm/.test(await text('#session-state'));) {
    await page.click('button[data-command="confirm"]');
    await page.waitForTimeout(2000);
  }
  check(!/awaiting_confirm/.test(await text('#session-state')), 'the confirm is taken once the cabin is empty: ' + await text('#session-answer'));
  await waitText('#session-state', /running/, 60000, 'the session runs again after the confirm');

  if (waitForQa) {
    await page.waitForFunction(() => window.hmi.parts.session && window.hmi.parts.session.last_sa_um > 0, null, { timeout: 900000, polling: 1000 });
    await page.waitForSelector('#qa-live div', { timeout: 60000 });
    log('ok: the first QA results are on the workpiece');
    await page.screenshot({ path: path.join(outDir, 'hmi_in_process.png') });
  }

  // The latency: a ROS message in at the HMI to the page updated.
  const lat = (await page.evaluate(() => window.hmi.latencies.slice())).sort((a, b) => a - b);
  const q = (p) => lat[Math.min(lat.length - 1, Math.round(p * (lat.length - 1)))];
  const figures = { updates: lat.length, median_ms: q(0.5), p95_ms: q(0.95), max_ms: lat[lat.length - 1] };
  log('latency, ROS message in to page updated:', JSON.stringify(figures));
  check(lat.length > 100, 'enough updates measured');
  fs.writeFileSync(path.join(outDir, 'hmi_latency.json'), JSON.stringify(figures, null, 1) + '\n');

  // After the process: the session's summary and its QA data.
  await page.click('button[data-view="afterprocess"]');
  await page.waitForSelector('#session-rows a');
  const sessionId = await page.evaluate(() => window.hmi.sessionId);
  await page.click(`#session-rows a[data-session="${sessionId}"]`);
  await waitText('#summary-steps', /qa_initial/, 20000, 'the summary lists the steps run');
  await waitText('#summary-messages', /.+/, 20000, 'and the session\'s messages');
  await waitText('#summary-user', /^anna$/, 20000, 'the session is the operator\'s who loaded it');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#summary-csv')]);
  const csvPath = path.join(outDir, `session_${sessionId}_qa.csv`);
  await download.saveAs(csvPath);
  const csv = fs.readFileSync(csvPath, 'utf8');
  check(csv.startsWith('session_id,step_run_id,step_index,step_id,row,col,x_m,y_m,sa_um,zone,verdict'), 'the QA CSV downloads');
  if (waitForQa) {
    const [x3p] = await Promise.all([page.waitForEvent('download'), page.click('#summary-x3p')]);
    const x3pPath = path.join(outDir, `session_${sessionId}_qa.x3p`);
    await x3p.saveAs(x3pPath);
    check(fs.readFileSync(x3pPath).subarray(0, 2).toString() === 'PK', 'the last QA measurement downloads as X3P (a zip)');
  } else {
    check(await page.locator('#summary-x3p').isHidden(), 'no X3P link before a QA measurement');
  }
  const report = await page.request.get(new URL(`/api/sessions/${sessionId}/report.html`, url).toString());
  check(report.ok() && /Polishing session/.test(await report.text()) && /qa_initial/.test(await report.text()), 'the session\'s report page');
  await page.screenshot({ path: path.join(outDir, 'hmi_after_process.png'), fullPage: true });
  log('screenshot', path.join(outDir, 'hmi_after_process.png'));

  // A finished session with two QA measurements (hmi_browser.test seeds it: hmi_seed_history):
  // the verdict per zone, before/after, the zoom to a region, the suggestion with its evidence.
  const history = process.env.HMI_HISTORY_SESSION;
  if (history) {
    await page.click('button[data-view="afterprocess"]');
    await page.waitForSelector(`#session-rows a[data-session="${history}"]`);
    await page.click(`#session-rows a[data-session="${history}"]`);
    await waitText('#summary-user', /^history$/, 20000, 'the seeded session is shown');
    await waitText('#summary-verdict', /^warn$/, 20000, 'the last QA: warn (one cavity patch at 0.10 um, over its warn limit)');
    await waitText('#summary-zone-rows', /cavity\t16\t0\.038\t0\.100\t0\.050 \/ 0\.080 \/ 0\.120\twarn\t0\.335 → 0\.038 \(-89 %\)/, 10000,
                   'the cavity: mean, worst, its bands, warn, and before → after');
    await waitText('#summary-zone-rows', /rim\t32\t0\.034\t0\.037\t0\.150 \/ 0\.250 \/ 0\.400\tgo/, 10000, 'the rim: go');
    const patch = page.locator('#summary-qa div[data-row="2"][data-col="3"]');
    check(await patch.innerText() === '0.330→0.100' && /v-no-go/.test(await patch.getAttribute('class')),
          'the patch at row 2, col 3: before → after, no-go');
    check(await page.locator('#summary-qa div').count() === 48, 'the whole area: 48 patches');
    await page.click('#summary-qa div[data-row="1"][data-col="2"]');
    await page.click('#summary-qa div[data-row="4"][data-col="5"]', { modifiers: ['Shift'] });
    await waitText('#qa-region', /^zoomed: rows 1–4, cols 2–5 of 6 × 8 \(x 0\.100–0\.300 m, y 0\.050–0\.250 m\), 16 patches, mean Sa 0\.038 µm$/,
                   10000, 'zoomed to the cavity');
    check(await page.locator('#summary-qa div').count() === 16, 'and only its 16 patches drawn');
    await page.screenshot({ path: path.join(outDir, 'hmi_qa_zoom.png'), fullPage: true });
    await page.click('#qa-whole');
    check(await page.locator('#summary-qa div').count() === 48, 'the whole area again');
    await waitText('#suggestion-query', /starting at Sa 0\.335 µm \(the first QA measurement \(step qa_initial\)\), to reach 0\.050 µm \(zone cavity's target\)/,
                   20000, 'the suggestion says what it is for');
    await waitText('#suggestion-rows', new RegExp('^AF\tcontact_force_n=30, feed_mm_s=45, passes=2, spindle_speed_rpm=8000\tsession ' + history + ','),
                   10000, 'the AF parameters of the run that reached the target');
    check(await page.locator('#evidence-rows tr').count() >= 1, 'with its evidence');
  }

  // Without the CSRF token a state change is refused, in the browser too.
  const noCsrf = await page.evaluate(async () => (await fetch('/api/session/pause', { method: 'POST', body: '{}' })).status);
  check(noCsrf === 403, 'a POST without the CSRF token is refused (403)');
  check(!failed, 'no script error on the page: ' + pageErrors.join(' | '));
} catch (e) {
  failed = true;
  // What the page showed when it failed, so that a CI log's last lines say why.
  if (page) {
    const shown = await page.evaluate(() => Object.fromEntries(
      ['#link', '#safety-state', '#safety-answer', '#session-state', '#session-answer', '#persons', '#doors', '#param-answer']
        .map((s) => [s, (document.querySelector(s)?.innerText || '').slice(0, 160)]))).catch((err) => ({ unreadable: err.message }));
    console.error('[hmi_browser] the page showed:', JSON.stringify(shown));
    await page.screenshot({ path: path.join(outDir, 'hmi_failure.png') }).catch(() => {});
  }
  if (pageErrors.length) console.error('[hmi_browser] script errors on the page:', pageErrors.join(' | '));
  console.error('[hmi_browser] FAILED after', ((Date.now() - t0) / 1000).toFixed(1), 's:', e.message.split('\n').slice(0, 4).join(' / '));
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
