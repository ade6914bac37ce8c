/**
 * The projection's error heatmap |u_fit − u|. A 3D field's report holds the whole error volume:
 * an axis select and an index slider cut any slice of it in the browser (no request), the slice's
 * coordinate beside them. A 2D field is its one slice and shows no controls.
 */
import { h, labelled } from '../../view/dom';
import type { AxisName, ProjectionReport } from '../../api/projectClient';
import {
  blockNote,
  type DecodedErrorVolume,
  decodeErrorVolume,
  errorVolumeSlice,
  middleIndex,
} from './errorVolumeSlice';
import { SliceView } from './projectSliceView';

const QUANTITY = '|u_fit − u|';

export class ErrorSliceView {
  readonly element: HTMLElement;
  private readonly view: SliceView;
  private readonly controls: HTMLElement;
  private readonly axis: HTMLSelectElement;
  private readonly index: HTMLInputElement;
  private readonly where: HTMLOutputElement;
  private readonly note: HTMLElement;
  private volume: DecodedErrorVolume | null = null;
  private fieldMax = 0;

  constructor(doc: Document) {
    this.view = new SliceView(doc, 'project-error-slice');
    this.axis = h(
      doc,
      'select',
      { name: 'errorAxis', 'data-testid': 'project-error-axis' },
      ...(['x', 'y', 'z'] as const).map((a) => h(doc, 'option', { value: a }, a)),
    );
    this.index = h(doc, 'input', {
      type: 'range',
      min: 0,
      step: 1,
      name: 'errorIndex',
      'data-testid': 'project-error-index',
    });
    this.where = h(doc, 'output', { 'data-testid': 'project-error-where' });
    this.note = h(doc, 'p', {
      class: 'jf-hint',
      'data-testid': 'project-error-note',
    });
    this.controls = h(
      doc,
      'div',
      { class: 'jf-row jf-slice-controls', hidden: true },
      labelled(doc, 'Error slice axis', this.axis),
      labelled(doc, 'Error slice index', this.index),
      this.where,
    );
    this.element = h(doc, 'div', {}, this.controls, this.view.element, this.note);
    this.axis.addEventListener('change', () => {
      if (this.volume === null) return;
      this.drawVolume(
        this.axis.value as AxisName,
        middleIndex(this.volume, this.axis.value as AxisName),
      );
    });
    this.index.addEventListener('input', () =>
      this.drawVolume(this.axis.value as AxisName, Number(this.index.value)),
    );
  }

  /** The report's heatmap: the volume's middle z slice in 3D, the whole field in 2D. */
  show(report: ProjectionReport): void {
    this.fieldMax = report.max;
    this.volume = report.errorVolume ? decodeErrorVolume(report.errorVolume) : null;
    this.controls.hidden = this.volume === null;
    if (this.volume === null) {
      const es = report.errorSlice;
      this.note.textContent = '';
      const where =
        es.count > 1
          ? `slice ${es.axis} = ${es.coordinate.toPrecision(3)} (index ${es.index} of ${es.count})`
          : 'the whole 2D field';
      this.view.draw(
        {
          image: es.image,
          uRange: es.uRange,
          vRange: es.vRange,
          axes: [es.uAxis, es.vAxis],
          quantity: QUANTITY,
        },
        `Error of the particles on ${where}; max ${report.max.toPrecision(3)}.`,
      );
      return;
    }
    this.note.textContent = blockNote(this.volume);
    this.axis.value = 'z';
    this.drawVolume('z', middleIndex(this.volume, 'z'));
  }

  private drawVolume(axis: AxisName, index: number): void {
    const volume = this.volume;
    if (volume === null) return;
    const s = errorVolumeSlice(volume, axis, index);
    this.index.max = String(s.count - 1);
    this.index.value = String(s.index);
    const at = `${s.axis} = ${s.coordinate.toPrecision(3)}`;
    this.index.setAttribute('aria-valuetext', at);
    this.where.textContent = `${at} (index ${s.index} of ${s.count})`;
    Object.assign(this.view.element.dataset, {
      axis: s.axis,
      index: String(s.index),
    });
    const [first, last] = s.samples;
    const samples = first === last ? `sample ${first}` : `samples ${first}–${last}`;
    this.view.draw(
      {
        image: s.image,
        uRange: s.uRange,
        vRange: s.vRange,
        axes: [s.uAxis, s.vAxis],
        quantity: QUANTITY,
      },
      `Error of the particles on slice ${s.axis} = ${s.coordinate.toPrecision(3)} ` +
        `(${samples} of ${volume.fieldResolution['xyz'.indexOf(s.axis)]}), ${s.uAxis} → right, ` +
        `${s.vAxis} → up; max ${s.sliceMax.toPrecision(3)} here, ` +
        `${this.fieldMax.toPrecision(3)} over the field (one colour scale for every slice).`,
    );
  }
}
