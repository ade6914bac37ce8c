/**
 * A slice image (speed, divergence or error) on a canvas, streamlines drawn over it, and a colour
 * bar with its range. The canvas keeps the box's aspect ratio; v grows upwards.
 */
import { append, h, replaceChildren } from '../../view/dom';
import type { ScalarImage } from '../../api/projectClient';
import { colorBarGradient, imagePixels, num } from './projectReport';

export interface SliceDrawing {
  readonly image: ScalarImage;
  readonly uRange: readonly [number, number];
  readonly vRange: readonly [number, number];
  readonly lines?: readonly { readonly points: readonly (readonly number[])[] }[];
  /** Axis names for the caption, e.g. ["x", "y"]. */
  readonly axes: readonly [string, string];
  readonly quantity: string;
}

/** Canvas size (CSS pixels) for a box, the longer side `longest`. */
export function canvasSize(
  uRange: readonly [number, number],
  vRange: readonly [number, number],
  longest = 320,
): [number, number] {
  const du = uRange[1] - uRange[0];
  const dv = vRange[1] - vRange[0];
  const scale = longest / Math.max(du, dv);
  return [Math.max(16, Math.round(du * scale)), Math.max(16, Math.round(dv * scale))];
}

export class SliceView {
  readonly element: HTMLElement;
  readonly canvas: HTMLCanvasElement;
  private readonly bar: HTMLElement;
  private readonly caption: HTMLElement;

  constructor(
    private readonly doc: Document,
    testId: string,
  ) {
    this.canvas = h(doc, 'canvas', { class: 'jf-slice-canvas', 'data-testid': `${testId}-canvas` });
    this.bar = h(doc, 'div', { class: 'jf-colorbar' });
    this.caption = h(doc, 'p', { class: 'jf-hint', 'data-testid': `${testId}-caption` });
    this.element = h(
      doc,
      'figure',
      { class: 'jf-slice', 'data-testid': testId },
      this.canvas,
      this.bar,
      this.caption,
    );
  }

  draw(drawing: SliceDrawing, caption: string): void {
    const { image, uRange, vRange } = drawing;
    const [width, height] = canvasSize(uRange, vRange);
    this.canvas.width = width;
    this.canvas.height = height;
    const lines = drawing.lines ?? [];
    Object.assign(this.canvas.dataset, {
      width: String(image.width),
      height: String(image.height),
      lines: String(lines.length),
      min: String(image.min),
      max: String(image.max),
    });
    this.canvas.setAttribute(
      'aria-label',
      `${drawing.quantity} on the slice, ${image.width} × ${image.height} samples`,
    );
    const ctx = this.canvas.getContext('2d');
    if (ctx) this.paint(ctx, drawing, width, height);
    this.caption.textContent = caption;
    const doc = this.doc;
    const low = image.symmetric ? -Math.max(Math.abs(image.min), Math.abs(image.max)) : image.min;
    replaceChildren(
      this.bar,
      h(doc, 'span', {}, num(low)),
      h(doc, 'span', {
        class: 'jf-colorbar-ramp',
        style: `background: ${colorBarGradient(image.symmetric)}`,
      }),
      h(doc, 'span', {}, num(image.max)),
      h(doc, 'span', { class: 'jf-hint' }, drawing.quantity),
    );
  }

  private paint(
    ctx: CanvasRenderingContext2D,
    drawing: SliceDrawing,
    width: number,
    height: number,
  ): void {
    const { image, uRange, vRange } = drawing;
    const small = this.doc.createElement('canvas');
    small.width = image.width;
    small.height = image.height;
    const sctx = small.getContext('2d');
    if (!sctx) return;
    sctx.putImageData(new ImageData(imagePixels(image), image.width, image.height), 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(small, 0, 0, width, height);
    const x = (u: number) => ((u - uRange[0]) / (uRange[1] - uRange[0])) * width;
    const y = (v: number) => height - ((v - vRange[0]) / (vRange[1] - vRange[0])) * height;
    ctx.strokeStyle = 'rgb(255 255 255 / 80%)';
    ctx.lineWidth = 1;
    for (const line of drawing.lines ?? []) {
      ctx.beginPath();
      line.points.forEach(([u, v], i) =>
        i === 0 ? ctx.moveTo(x(u), y(v)) : ctx.lineTo(x(u), y(v)),
      );
      ctx.stroke();
    }
  }

  clear(): void {
    const ctx = this.canvas.getContext('2d');
    ctx?.clearRect(0, 0, this.canvas.width, this.canvas.height);
    replaceChildren(this.bar);
    this.caption.textContent = '';
  }
}

/** A definition list of (label, value) rows. */
export function definitionList(
  doc: Document,
  rows: readonly (readonly [string, string])[],
  testId: string,
): HTMLDListElement {
  const list = h(doc, 'dl', { class: 'jf-report', 'data-testid': testId });
  for (const [label, value] of rows) append(list, h(doc, 'dt', {}, label), h(doc, 'dd', {}, value));
  return list;
}
