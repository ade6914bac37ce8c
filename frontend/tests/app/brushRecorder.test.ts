// @vitest-environment jsdom
import { describe, expect, it, vi } from 'vitest';
import { BrushRecorder } from '../../src/app/brushRecorder';

const pointer = (type: string, x: number) =>
  Object.assign(new Event(type, { bubbles: true, cancelable: true }), { clientX: x, clientY: 0 });

describe('BrushRecorder', () => {
  it('records one armed drag with its times, hides it from the tools and disarms', () => {
    const root = document.createElement('div');
    const canvas = document.createElement('canvas');
    root.append(canvas);
    const tool = vi.fn();
    canvas.addEventListener('pointerdown', tool);
    canvas.addEventListener('pointermove', tool);
    let now = 1000;
    const strokes: unknown[] = [];
    const brush = new BrushRecorder(
      root,
      { clientToPlane: (x) => [x / 100, 0] },
      (s) => strokes.push(s),
      () => now,
    );
    canvas.dispatchEvent(pointer('pointermove', 5)); // not armed: the tools see it
    expect(tool).toHaveBeenCalledTimes(1);
    brush.arm();
    expect(root.dataset.brush).toBe('armed');
    canvas.dispatchEvent(pointer('pointerdown', 0));
    now += 100;
    canvas.dispatchEvent(pointer('pointermove', 50));
    now += 100;
    canvas.dispatchEvent(pointer('pointerup', 100));
    expect(tool).toHaveBeenCalledTimes(1);
    expect(strokes).toEqual([
      [
        { t: 0, position: [0, 0] },
        { t: 0.1, position: [0.5, 0] },
        { t: 0.2, position: [1, 0] },
      ],
    ]);
    expect(brush.armed).toBe(false);
    expect(root.dataset.brush).toBeUndefined();
    canvas.dispatchEvent(pointer('pointermove', 5));
    expect(tool).toHaveBeenCalledTimes(2);
  });
});
