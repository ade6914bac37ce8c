/** The help overlay listing the keyboard shortcuts (toggled with ?). */
import { SHORTCUTS } from '../interaction/shortcuts';

export class HelpOverlay {
  constructor(private readonly root: HTMLElement) {
    root.setAttribute('role', 'dialog');
    root.setAttribute('aria-label', 'Keyboard shortcuts');
    const title = document.createElement('h2');
    title.textContent = 'Keyboard shortcuts';
    const list = document.createElement('dl');
    for (const s of SHORTCUTS) {
      const dt = document.createElement('dt');
      const kbd = document.createElement('kbd');
      kbd.textContent = s.keys;
      dt.appendChild(kbd);
      const dd = document.createElement('dd');
      dd.textContent = s.description;
      list.append(dt, dd);
    }
    const mouse = document.createElement('p');
    mouse.textContent =
      '2D: right or middle drag pans, wheel zooms. 3D: left drag orbits, right drag pans, wheel ' +
        'zooms; the arrows move the selected particle.';
    const close = document.createElement('button');
    close.type = 'button';
    close.textContent = 'Close';
    close.addEventListener('click', () => this.hide());
    root.append(title, list, mouse, close);
    this.hide();
  }

  get visible(): boolean {
    return !this.root.hidden;
  }

  toggle(): void {
    this.root.hidden = !this.root.hidden;
  }

  hide(): void {
    this.root.hidden = true;
  }
}
