/**
 * The brush: while armed, one press-drag-release on the viewport is recorded as a stroke (points
 * on the scene's plane with the injected clock's times) and handed over; the editor's own pointer
 * tools do not see that gesture (the recorder listens first, in the capture phase, and stops the
 * events). It disarms itself after the stroke. `onDraw` sees the samples so far after each one
 * (the deformed grid follows the stroke while it is drawn).
 */
import type { StrokeSample } from '../model/brushStroke';

export interface BrushGeometry {
  /** The point of the scene's plane under client (x, y), or null. */
  clientToPlane(clientX: number, clientY: number): number[] | null;
}

export class BrushRecorder {
  private samples: StrokeSample[] | null = null;
  private started = 0;
  private armedFlag = false;
  private readonly handlers: [string, (event: PointerEvent) => void][] = [
    ['pointerdown', (e) => this.down(e)],
    ['pointermove', (e) => this.move(e)],
    ['pointerup', (e) => this.up(e)],
  ];

  constructor(
    private readonly target: HTMLElement,
    private readonly geometry: BrushGeometry,
    private readonly onStroke: (samples: StrokeSample[]) => void,
    private readonly now: () => number = () => performance.now(),
    private readonly onDraw: (samples: readonly StrokeSample[]) => void = () => {},
  ) {}

  get armed(): boolean {
    return this.armedFlag;
  }

  arm(): void {
    if (this.armedFlag) return;
    this.armedFlag = true;
    for (const [type, handler] of this.handlers)
      this.target.addEventListener(type, handler as EventListener, { capture: true });
    this.target.dataset.brush = 'armed';
  }

  disarm(): void {
    if (!this.armedFlag) return;
    this.armedFlag = false;
    this.samples = null;
    for (const [type, handler] of this.handlers)
      this.target.removeEventListener(type, handler as EventListener, { capture: true });
    delete this.target.dataset.brush;
  }

  private take(event: PointerEvent): void {
    event.preventDefault();
    event.stopImmediatePropagation();
  }

  private record(event: PointerEvent): void {
    const point = this.geometry.clientToPlane(event.clientX, event.clientY);
    if (point && this.samples) {
      this.samples.push({ t: (this.now() - this.started) / 1000, position: point });
      this.onDraw(this.samples);
    }
  }

  private down(event: PointerEvent): void {
    this.take(event);
    this.started = this.now();
    this.samples = [];
    this.record(event);
  }

  private move(event: PointerEvent): void {
    if (!this.samples) return;
    this.take(event);
    this.record(event);
  }

  private up(event: PointerEvent): void {
    if (!this.samples) return;
    this.take(event);
    this.record(event);
    const samples = this.samples;
    this.disarm();
    this.onStroke(samples);
  }
}
