import { describe, expect, it } from 'vitest';
import { bakeElement } from '../../src/interaction/bakeElement';
import { GeneratedPick } from '../../src/interaction/generatedPick';
import type { Particle } from '../../src/model/document';
import { History } from '../../src/model/history';
import { fixtureDoc } from '../model/fixtures';

/** Particles as the solver returns them for the element "ring" (free, element named). */
const solvedRing: Particle[] = [
  { position: [2, 0], sigma: 0.4, order: 0, momentum: [0, 1.5], element: 'ring', id: 'ring-0' },
  { position: [-2, 0], sigma: 0.8, order: 0, momentum: [0, -1.5], element: 'ring', id: 'ring-1' },
];

describe('bakeElement', () => {
  it('replaces the element by its solved particles as one undo step, and selects them', () => {
    const doc = fixtureDoc();
    const history = new History();
    const before = structuredClone(doc.scene);
    const ringKey = doc.state.elementKeys[doc.scene.elements.findIndex((e) => e.id === 'ring')];
    const keys = bakeElement(doc, history, ringKey, solvedRing);
    expect(doc.scene.elements.map((e) => e.id)).toEqual(['loop', 'lattice']);
    expect(doc.scene.particles.slice(-2)).toEqual([
      { position: [2, 0], sigma: 0.4, order: 0, momentum: [0, 1.5] },
      { position: [-2, 0], sigma: 0.8, order: 0, momentum: [0, -1.5] },
    ]);
    expect(doc.selection.particles).toEqual(keys);
    expect(history.undoCount).toBe(1);
    history.undo();
    expect(doc.scene).toEqual(before);
  });

  it('refuses an element that has not been solved, naming it', () => {
    const doc = fixtureDoc();
    const history = new History();
    expect(() => bakeElement(doc, history, doc.state.elementKeys[1], [])).toThrow(
      /element "ring" has no solved particles yet/,
    );
    expect(history.undoCount).toBe(0);
  });
});

describe('GeneratedPick', () => {
  it('follows the solves and ends when the selection moves elsewhere', () => {
    const doc = fixtureDoc();
    const pick = new GeneratedPick(doc);
    const seen: (number | null)[] = [];
    pick.events.on('changed', ({ picked }) => seen.push(picked?.index ?? null));
    const ringKey = doc.state.elementKeys[1];
    pick.setSolved([doc.scene.particles[0], ...solvedRing]);
    doc.select({ elements: [ringKey] });
    pick.pick({ elementKey: ringKey, position: [-2, 0] });
    expect(pick.picked).toMatchObject({ index: 1, elementId: 'ring', elementKey: ringKey });
    expect(pick.particlesOf(ringKey)).toHaveLength(2);
    // a new solve: the same particle again, new values
    const moved = solvedRing.map((p): Particle => ({ ...p, momentum: [0, 2] }));
    pick.setSolved(moved);
    expect(pick.picked!.particle.momentum).toEqual([0, 2]);
    doc.select({ particles: [doc.state.particleKeys[0]] });
    expect(pick.picked).toBeNull();
    expect(seen).toEqual([1, 1, null]);
  });
});
