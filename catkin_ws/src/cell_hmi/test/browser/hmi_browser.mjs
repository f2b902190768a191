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
import { chromium } from 'playwright-core';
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

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync'],
});
let failed = false;
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1100 }, acceptDownloads: true });
  const page = await context.newPage();
  page.on('pageerror', (e) => { log('page error:', e.message); failed = true; });
  const text = (sel) => page.locator(sel).innerText();
  const waitText = async (sel, re, timeout, what) => {
    await page.waitForFunction(([s, r]) => new RegExp(r).test(document.querySelector(s)?.innerText || ''), [sel, re.source],
                               { timeout, polling: 100 });
    log('ok:', what, '->', (await text(sel)).slice(0, 120));
  };

  // The first supervisor (made by the HMI on its first start) adds an operator, through the API.
  await page.goto(url);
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

  // Load and start the shipped strategy, in cascade.
  await page.selectOption('#strategy', 'mould_insert_A');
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

  // Without the CSRF token a state change is refused, in the browser too.
  const noCsrf = await page.evaluate(async () => (await fetch('/api/session/pause', { method: 'POST', body: '{}' })).status);
  check(noCsrf === 403, 'a POST without the CSRF token is refused (403)');
  check(!failed, 'no script error on the page');
} catch (e) {
  console.error('[hmi_browser] FAILED:', e.message);
  failed = true;
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
