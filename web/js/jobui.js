// Submitting a job and watching it: a progress bar, its status, and a link to the job.
import { h } from './dom.js';
import { post, waitJob, problemText } from './api.js';

export function jobPanel() {
  const el = h('div', { class: 'job-panel', 'aria-live': 'polite' });
  return el;
}

// Submits the job request, shows progress in panel, resolves with the finished job.
export async function runJob(ctx, panel, request) {
  const bar = h('progress', { max: 1, value: 0, 'aria-label': 'job progress' });
  const state = h('span', { class: 'job-state' }, 'submitting…');
  panel.replaceChildren(h('div', { class: 'actions' }, bar, state));
  let job;
  try {
    job = await post('jobs', request);
  } catch (e) {
    panel.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, `Refused: ${problemText(e)}`));
    throw e;
  }
  const link = h('a', { href: `#/jobs/${job.id}` }, `job ${job.id}`);
  panel.replaceChildren(h('div', { class: 'actions' }, bar, state, link));
  panel.dataset.jobId = String(job.id);
  const done = await waitJob(job.id, (j) => {
    bar.value = j.progress ?? 0;
    state.textContent = `${j.status} ${Math.round((j.progress ?? 0) * 100)} %`;
  }, ctx.alive);
  panel.dataset.status = done.status;
  if (done.status !== 'succeeded') {
    panel.append(h('p', { class: 'msg error', role: 'alert' }, `Job ${done.id} ${done.status}${done.error ? ': ' + done.error : ''}`));
  }
  return done;
}

// The link to the job that made a model or a controller (its job_id; null for an entered one).
export function madeBy(jobId) {
  return jobId == null ? null : h('a', { href: `#/jobs/${jobId}`, id: 'made-by-job', 'data-job': jobId }, `made by job ${jobId}`);
}
