// The confirmation dialog (<dialog id="confirm-dialog">): confirmAction(title, text, yesLabel)
// opens it modally and resolves true on #confirm-yes, false on #confirm-no or Escape.

const dialog = () => document.getElementById('confirm-dialog');

export function confirmAction(title, text, yesLabel = 'Confirm') {
  const d = dialog();
  document.getElementById('confirm-title').textContent = title;
  document.getElementById('confirm-text').textContent = text;
  document.getElementById('confirm-yes').textContent = yesLabel;
  return new Promise((resolve) => {
    const yes = document.getElementById('confirm-yes');
    const no = document.getElementById('confirm-no');
    const done = (value) => {
      yes.removeEventListener('click', onYes);
      no.removeEventListener('click', onNo);
      d.removeEventListener('cancel', onCancel);
      if (d.open) d.close();
      resolve(value);
    };
    const onYes = () => done(true);
    const onNo = () => done(false);
    const onCancel = (e) => {
      e.preventDefault();
      done(false);
    };
    yes.addEventListener('click', onYes);
    no.addEventListener('click', onNo);
    d.addEventListener('cancel', onCancel);
    if (d.open) d.close();
    d.showModal();
    no.focus();
  });
}
