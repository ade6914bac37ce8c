/**
 * The export report as a definition list: divergence on the grid (finite differences) next to the
 * analytic value, scale, size, warnings.
 */
import { append, h, replaceChildren } from '../../view/dom';
import type { ExportReport } from '../../api/exportsClient';

const number = (value: unknown, digits = 3) =>
  typeof value === 'number' && Number.isFinite(value) ? value.toPrecision(digits) : '—';

/** Rows (label, value) of a report, in the order shown. */
export function reportRows(report: ExportReport): [string, string][] {
  const rows: [string, string][] = [];
  if (report.resolution) rows.push(['Grid', report.resolution.join(' × ')]);
  if (report.particles !== undefined) rows.push(['Particles', String(report.particles)]);
  if (report.fdMaxAbsDiv !== undefined) {
    rows.push(['max |div u| on the grid (finite differences)', number(report.fdMaxAbsDiv)]);
    rows.push(['mean |div u| on the grid (finite differences)', number(report.fdMeanAbsDiv)]);
    rows.push(['max |div u| of the analytic field', number(report.analyticMaxAbsDiv)]);
  }
  if (report.maxSpeed !== undefined) rows.push(['max |u|', number(report.maxSpeed)]);
  if (report.normalized)
    rows.push(['Normalised: velocities scaled by', number(report.normalizationScale, 6)]);
  if (report.preset) rows.push(['Axis preset', String(report.preset)]);
  if (report.bytes !== undefined)
    rows.push(['File size', `${report.bytes.toLocaleString('en-US')} bytes`]);
  return rows;
}

export function renderReport(
  doc: Document,
  target: HTMLElement,
  report: ExportReport | null,
  filename: string,
): void {
  if (report === null) {
    replaceChildren(target, h(doc, 'p', {}, `Downloaded ${filename} (no report sent).`));
    return;
  }
  const list = h(doc, 'dl', { class: 'jf-report' });
  for (const [label, value] of reportRows(report))
    append(list, h(doc, 'dt', {}, label), h(doc, 'dd', {}, value));
  replaceChildren(target, h(doc, 'h3', {}, `Report: ${filename}`), list);
  const extra = [
    ...(report.warnings ?? []).map((w) => ['warning', w]),
    ...(report.notes ?? []).map((n) => ['note', n]),
  ];
  if (extra.length > 0) {
    append(
      target,
      h(
        doc,
        'ul',
        { class: 'jf-plan' },
        ...extra.map(([level, text]) => h(doc, 'li', { 'data-level': level }, text)),
      ),
    );
  }
}
