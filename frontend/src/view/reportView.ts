/**
 * The solve report panel: particle counts, residual, condition, max |div u|, warnings, removed
 * traces.
 */
import type { SolveReport } from '../api/sessionMessages';

export interface ReportLine {
  readonly label: string;
  readonly value: string;
  readonly key: string;
}

const fmt = (x: unknown): string =>
  typeof x === 'number' && Number.isFinite(x) ? Number(x.toPrecision(3)).toExponential(2) : '–';

/** The lines shown for `report` (pure, tested). */
export function reportLines(report: SolveReport): ReportLine[] {
  const lines: ReportLine[] = [
    {
      key: 'particles',
      label: 'particles',
      value: `${report.particles} (${report.constrained} constrained, ${report.free} free)`,
    },
  ];
  if (typeof report.maxDivergence === 'number')
    lines.push({ key: 'divergence', label: 'max |div u|', value: fmt(report.maxDivergence) });
  if (typeof report.residual === 'number')
    lines.push({ key: 'residual', label: 'residual', value: fmt(report.residual) });
  if (typeof report.condition === 'number')
    lines.push({ key: 'condition', label: 'condition', value: fmt(report.condition) });
  const removed = Array.isArray(report.removedTrace)
    ? (report.removedTrace as { source: string; trace: number }[])
    : [];
  for (const r of removed) {
    lines.push({
      key: 'trace',
      label: 'trace removed',
      value: `${fmt(r.trace)} from the target gradient of ${r.source} (divergence-free fields ` +
          `have trace-free gradients)`,
    });
  }
  for (const w of report.warnings) lines.push({ key: 'warning', label: 'warning', value: w });
  return lines;
}

/**
 * Renders the report into its injected root (text only, never innerHTML). A report with the
 * same rows as the one shown (every solve of a drag) only rewrites the values that changed, so
 * the page lays out and repaints no more than those words.
 */
export class ReportView {
  private shownKeys = '';

  constructor(private readonly root: HTMLElement) {
    root.setAttribute('aria-label', 'solve report');
    this.clear();
  }

  show(report: SolveReport): void {
    const lines = reportLines(report);
    const keys = lines.map((l) => `${l.key}|${l.label}`).join('\n');
    if (keys === this.shownKeys) {
      lines.forEach((line, i) => {
        const value = this.root.children[i].querySelector('.value')!;
        if (value.textContent !== line.value) value.textContent = line.value;
      });
    } else {
      this.root.replaceChildren(...lines.map((line) => row(line)));
      this.shownKeys = keys;
    }
    const div = report.maxDivergence;
    this.root.dataset.maxDivergence = typeof div === 'number' ? String(div) : '';
  }

  clear(): void {
    this.root.replaceChildren();
    this.shownKeys = '';
    this.root.dataset.maxDivergence = '';
  }
}

function row(line: ReportLine): HTMLElement {
  const el = document.createElement('div');
  el.className = `report-${line.key}`;
  el.dataset.key = line.key;
  const label = document.createElement('span');
  label.className = 'label';
  label.textContent = `${line.label}: `;
  const value = document.createElement('span');
  value.className = 'value';
  value.textContent = line.value;
  el.append(label, value);
  return el;
}
