import { describe, expect, it } from 'vitest';
import { Emitter } from '../../src/model/emitter';

interface Events {
  moved: { x: number };
  cleared: undefined;
}

describe('Emitter', () => {
  it('delivers payloads to listeners of that event only, in subscription order', () => {
    const emitter = new Emitter<Events>();
    const seen: string[] = [];
    emitter.on('moved', ({ x }) => seen.push(`a${x}`));
    emitter.on('moved', ({ x }) => seen.push(`b${x}`));
    emitter.on('cleared', () => seen.push('cleared'));
    emitter.emit('moved', { x: 1 });
    expect(seen).toEqual(['a1', 'b1']);
  });

  it('unsubscribes through the returned function and through off', () => {
    const emitter = new Emitter<Events>();
    let count = 0;
    const listener = () => (count += 1);
    const stop = emitter.on('moved', listener);
    emitter.emit('moved', { x: 0 });
    stop();
    emitter.emit('moved', { x: 0 });
    expect(count).toBe(1);
    emitter.on('moved', listener);
    emitter.off('moved', listener);
    emitter.emit('moved', { x: 0 });
    expect(count).toBe(1);
    expect(emitter.listenerCount('moved')).toBe(0);
  });

  it('lets a listener unsubscribe itself during emit without skipping the next one', () => {
    const emitter = new Emitter<Events>();
    const seen: string[] = [];
    const stop = emitter.on('moved', () => {
      seen.push('first');
      stop();
    });
    emitter.on('moved', () => seen.push('second'));
    emitter.emit('moved', { x: 0 });
    emitter.emit('moved', { x: 0 });
    expect(seen).toEqual(['first', 'second', 'second']);
  });
});
