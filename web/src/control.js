// Control: the operator token (entered once, kept in sessionStorage "hitch.token"), the
// controller structure (POST /api/v1/mode) and engage / disengage (POST /api/v1/engage,
// /disengage), each after a confirmation dialog. The answer, accepted or refused with its
// reason (409 refusal + message, 401/403), is shown in #control-message (data-ok).

import { api, describeError, getToken, setToken } from './api.js';
import { confirmAction } from './dialog.js';

const $ = (id) => document.getElementById(id);

/** The token field in the header. onSaved() runs after a change (e.g. to reopen the stream). */
export function initToken(onSaved) {
  const input = $('token-input');
  const state = $('token-state');
  const show = () => {
    const saved = Boolean(getToken());
    state.textContent = saved ? '✓ saved' : 'no token';
    state.title = saved ? 'kept for this browser session' : 'needed to change anything';
    state.dataset.saved = String(saved);
    input.placeholder = saved ? '•••••• saved' : 'API token';
  };
  const commit = () => {
    setToken(input.value.trim());
    input.value = '';
    show();
    onSaved();
  };
  $('token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    commit();
  });
  show();
}

export class Control {
  constructor() {
    this.select = $('mode-select');
    this.message = $('control-message');
    this.buttons = [$('mode-apply'), $('engage'), $('disengage')];
    this.userChoseMode = false;
    this.mode = null;
    this.select.addEventListener('change', () => {
      this.userChoseMode = true;
    });
    $('mode-apply').addEventListener('click', () => this.applyMode());
    $('engage').addEventListener('click', () => this.engage());
    $('disengage').addEventListener('click', () => this.disengage());
  }

  /** The mode the vehicle reports; shown in the select until the user picks another. */
  syncMode(mode) {
    this.mode = mode;
    if (!this.userChoseMode && mode && this.select.value !== mode && document.activeElement !== this.select) {
      this.select.value = mode;
    }
  }

  async applyMode() {
    const mode = this.select.value;
    const text =
      mode === 'off'
        ? 'Switch the controller off? If guidance is engaged, this disengages it.'
        : `Switch the controller structure to "${mode}"? If guidance is engaged, the new structure takes over at once (a new run begins).`;
    if (!(await confirmAction('Switch the controller structure', text, `Switch to ${mode}`))) return;
    await this.send(() => api.setMode(mode), `Mode ${mode}`);
    this.userChoseMode = false;
  }

  async engage() {
    const ok = await confirmAction(
      'Engage guidance',
      `Engage guidance with the ${this.mode || 'selected'} controller? The tractor and the trailer will be steered.`,
      'Engage',
    );
    if (ok) await this.send(() => api.engage(), 'Engage');
  }

  async disengage() {
    const ok = await confirmAction('Disengage guidance', 'Disengage guidance? Steering returns to the driver.', 'Disengage');
    if (ok) await this.send(() => api.disengage(), 'Disengage');
  }

  async send(call, what) {
    for (const b of this.buttons) b.disabled = true;
    this.show(null, `${what}: sending…`);
    try {
      const answer = await call();
      if (answer.ok && answer.data) {
        this.show(true, `${what}: accepted — mode ${answer.data.mode}, state ${answer.data.state}`);
        if (answer.data.mode) this.syncMode(answer.data.mode);
      } else {
        this.show(false, `${what}: ${describeError(answer)}`);
      }
    } finally {
      for (const b of this.buttons) b.disabled = false;
    }
  }

  show(ok, message) {
    this.message.textContent = message;
    if (ok === null) delete this.message.dataset.ok;
    else this.message.dataset.ok = String(ok);
  }
}
