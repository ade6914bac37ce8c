// @vitest-environment jsdom
import { describe, expect, it, vi } from 'vitest';
import { HelpOverlay } from '../../src/view/helpOverlay';
import { maxSpeed, SpeedLegend } from '../../src/view/legend';
import { ReportView } from '../../src/view/reportView';
import { Toolbar } from '../../src/view/toolbar';

const root = () => document.body.appendChild(document.createElement('div'));

describe('DOM views (root injected)', () => {
  it('ReportView writes text rows and the max |div u| probe, and clears', () => {
    const el = root();
    const view = new ReportView(el);
    view.show({
      particles: 1,
      constrained: 0,
      free: 1,
      warnings: ['<b>careful</b>'],
      maxDivergence: 0.25,
    });
    expect(el.dataset.maxDivergence).toBe('0.25');
    expect(el.querySelector('[data-key="warning"] .value')!.textContent).toBe('<b>careful</b>');
    expect(el.querySelector('b')).toBeNull(); // text, never HTML
    view.clear();
    expect(el.children).toHaveLength(0);
  });

  it('ReportView rewrites only the values of a report with the same rows, and rebuilds when the ' +
      'rows change', () => {
    const el = root();
    const view = new ReportView(el);
    view.show({
      particles: 2,
      constrained: 2,
      free: 0,
      warnings: [],
      residual: 1e-15,
      condition: 20,
    });
    const rows = [...el.children];
    const residual = el.querySelector('[data-key="residual"] .value')!;
    view.show({
      particles: 2,
      constrained: 2,
      free: 0,
      warnings: [],
      residual: 3e-15,
      condition: 20,
    });
    expect([...el.children]).toEqual(rows); // the same elements
    expect(el.querySelector('[data-key="residual"] .value')).toBe(residual);
    expect(residual.textContent).toBe('3.00e-15');
    view.show({
      particles: 3,
      constrained: 3,
      free: 0,
      warnings: ['near-singular'],
      residual: 3e-15,
      condition: 20,
    });
    expect(el.children).toHaveLength(rows.length + 1);
    expect(el.querySelector('[data-key="warning"] .value')!.textContent).toBe('near-singular');
    expect(el.querySelector('[data-key="particles"] .value')!.textContent).toBe(
      '3 (3 constrained, 0 free)',
    );
    view.clear();
    view.show({ particles: 3, constrained: 3, free: 0, warnings: [] });
    expect(el.children).toHaveLength(1);
  });

  it('SpeedLegend shows the fastest speed and hides without lines', () => {
    const el = root();
    const legend = new SpeedLegend(el);
    expect(el.hidden).toBe(true);
    const lines = [
      {
        points: [
          [0, 0],
          [1, 0],
        ],
        speeds: [0.5, 2.345],
      },
    ];
    expect(maxSpeed(lines)).toBe(2.345);
    legend.set(lines);
    expect(el.hidden).toBe(false);
    expect(el.querySelector('.legend-max')!.textContent).toBe('2.35');
  });

  it('HelpOverlay lists the shortcuts and toggles', () => {
    const el = root();
    const help = new HelpOverlay(el);
    expect(help.visible).toBe(false);
    help.toggle();
    expect(help.visible).toBe(true);
    expect(el.textContent).toContain('Ctrl+Shift+Z');
    el.querySelector('button')!.click();
    expect(help.visible).toBe(false);
  });

  it('Toolbar buttons have tooltips, report the tool pressed and disable undo / redo', () => {
    const el = root();
    const actions = { tool: vi.fn(), undo: vi.fn(), redo: vi.fn(), help: vi.fn() };
    const bar = new Toolbar(el, actions);
    const buttons = [...el.querySelectorAll('button')];
    expect(buttons.every((b) => b.title.length > 0)).toBe(true);
    buttons.find((b) => b.textContent === 'Curve')!.click();
    expect(actions.tool).toHaveBeenCalledWith('curve');
    bar.setTool('select');
    expect(buttons.find((b) => b.textContent === 'Select')!.getAttribute('aria-pressed')).toBe(
      'true',
    );
    expect(buttons.find((b) => b.textContent === 'Undo')!.disabled).toBe(true);
    bar.setHistory(true, false);
    expect(buttons.find((b) => b.textContent === 'Undo')!.disabled).toBe(false);
  });
});
