/**
 * Pointer interaction of the editor: the tools (select, add, curve, smoke), picking, box select,
 * and drags of particles and curve control points as one undo step each. In 3D a drag on empty
 * space orbits the camera with every tool; the add, curve and smoke tools act on a plain click.
 * Changes the document only through commands and drags. Knows the view only through
 * `ViewGeometry` (tested with a fake).
 */
import { AddParticleCommand } from '../model/commands/addParticle';
import type { EditorDocument, Particle } from '../model/document';
import { ControlPointDrag, ParticleDrag } from '../model/drag';
import { Emitter } from '../model/emitter';
import type { History } from '../model/history';
import {
  indicesInRect,
  nearestWithin,
  rectFromCorners,
  type ScreenPoint,
  type ScreenRect,
} from './picking';
import type { PointerHandler, ViewportPointer } from './pointer';
import { CLAMP_HINT, clamped, clampOffset, clampPoint } from './boxClamp';
import { type SnapSettings, snappedOffset, snapPoint } from './snapping';

export type Tool = 'select' | 'add' | 'curve' | 'smoke';

export interface ViewGeometry {
  worldToClient(p: readonly number[]): [number, number];
  clientToPlane(clientX: number, clientY: number): number[] | null;
  readonly dim: 2 | 3;
}

export interface ControllerEvents {
  tool: { tool: Tool };
  /** The curve being drawn changed (control points so far). */
  draft: { points: readonly (readonly number[])[] };
  /** The box being dragged (client coordinates), or null when it ends. */
  box: { rect: ScreenRect | null };
  /** The smoke tool clicked at a point of the box (a puff of the smoke preview goes there). */
  puff: { position: number[] };
  /** Something to tell the user (a click outside the box, etc.). */
  /** A hint for the next action, or (warning) a notice about the one just made: it stays. */
  hint: { message: string; warning?: boolean };
  /** A generated particle was clicked (its element is selected): the one to inspect. */
  generated: { elementKey: string; position: readonly number[] };
  /** The particle under the pointer while no button is pressed (its index), or null. */
  hover: { index: number | null };
}

export const PICK_RADIUS_PX = 8;
export const CLICK_SLOP_PX = 4;

type Gesture =
  /** `place`: the tool acts on a click without drag (a drag is the camera's in 3D). */
  | { kind: 'click'; start: ScreenPoint; shift: boolean; place: boolean }
  | {
      kind: 'particles';
      start: ScreenPoint;
      startWorld: number[];
      anchor: number[];
      keys: string[];
      drag: ParticleDrag | null;
      /** Where the dragged particles were at the start (the box clamps the whole group). */
      from: number[][];
      /** The drag met the box (told once). */
      met: boolean;
    }
  | {
      kind: 'handle';
      start: ScreenPoint;
      key: string;
      index: number;
      drag: ControlPointDrag | null;
      met: boolean;
    }
  | { kind: 'box'; start: ScreenPoint; shift: boolean; rect: ScreenRect | null };

export interface ControllerOptions {
  /** The particle a click of the add tool makes at `position`. */
  newParticle?: (position: number[], dim: 2 | 3) => Particle;
  /** Grid snapping of placed points and drags (in 3D on the drawing plane: x and y). */
  snap?: SnapSettings;
}

export function defaultParticle(position: number[], dim: 2 | 3): Particle {
  return {
    position: position as Particle['position'],
    sigma: 0.5,
    order: 0,
    momentum: (dim === 2 ? [1, 0] : [1, 0, 0]) as Particle['momentum'],
  };
}

export class EditorController implements PointerHandler {
  readonly events = new Emitter<ControllerEvents>();
  private current: Tool = 'add';
  private gesture: Gesture | null = null;
  private draftPoints: number[][] = [];
  /** Element index of each generated particle on screen (from the last solve). */
  private generated: { position: readonly number[]; elementKey: string }[] = [];
  private hovered: number | null = null;

  constructor(
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly view: ViewGeometry,
    private readonly options: ControllerOptions = {},
  ) {}

  get tool(): Tool {
    return this.current;
  }

  get draft(): readonly (readonly number[])[] {
    return this.draftPoints;
  }

  setTool(tool: Tool): void {
    if (tool !== 'curve') this.clearDraft();
    this.current = tool;
    this.events.emit('tool', { tool });
  }

  /** Generated particles (solved) that select their element when clicked. */
  setGenerated(items: { position: readonly number[]; elementKey: string }[]): void {
    this.generated = items;
  }

  /** Hand the drawn control points over (Enter) and empty the draft. */
  takeDraft(): number[][] {
    const points = this.draftPoints;
    this.draftPoints = [];
    this.events.emit('draft', { points: this.draftPoints });
    return points;
  }

  clearDraft(): void {
    if (this.draftPoints.length === 0) return;
    this.draftPoints = [];
    this.events.emit('draft', { points: this.draftPoints });
  }

  /** Escape: cancel a running drag (nothing pushed), else the draft. */
  cancel(): void {
    const g = this.gesture;
    if (g && (g.kind === 'particles' || g.kind === 'handle')) g.drag?.cancel();
    if (g?.kind === 'box') this.events.emit('box', { rect: null });
    this.gesture = null;
    this.clearDraft();
  }

  down(e: ViewportPointer): boolean {
    const at = { x: e.clientX, y: e.clientY };
    if (this.current !== 'select') {
      this.gesture = { kind: 'click', start: at, shift: e.shiftKey, place: true };
      // 3D: a drag orbits with any tool; only a click without drag places
      return this.view.dim !== 3;
    }
    const handle = this.pickHandle(at);
    if (handle) {
      this.doc.select({ elements: [handle.key] });
      this.gesture = {
        kind: 'handle',
        start: at,
        key: handle.key,
        index: handle.index,
        drag: null,
        met: false,
      };
      return true;
    }
    const keys = this.doc.state.particleKeys;
    const hit = nearestWithin(
      this.doc.scene.particles.map((p) => this.screen(p.position)),
      at,
      PICK_RADIUS_PX,
    );
    if (hit >= 0) {
      const key = keys[hit];
      if (e.shiftKey) {
        this.doc.toggleSelection({ particles: [key] });
        this.gesture = null;
        return true;
      }
      if (!this.doc.selection.particles.includes(key)) this.doc.select({ particles: [key] });
      const world = this.view.clientToPlane(at.x, at.y);
      const anchor = [...this.doc.scene.particles[hit].position];
      this.gesture = world
        ? {
            kind: 'particles',
            start: at,
            startWorld: world,
            anchor,
            keys: [...this.doc.selection.particles],
            drag: null,
            from: this.doc.selection.particles.map((k) => [...this.doc.particle(k).position]),
            met: false,
          }
        : null;
      return true;
    }
    const gen = nearestWithin(
      this.generated.map((g) => this.screen(g.position)),
      at,
      PICK_RADIUS_PX,
    );
    if (gen >= 0) {
      const { elementKey, position } = this.generated[gen];
      if (e.shiftKey) this.doc.toggleSelection({ elements: [elementKey] });
      else {
        this.doc.select({ elements: [elementKey] });
        this.events.emit('generated', { elementKey, position });
      }
      this.gesture = null;
      return true;
    }
    if (this.view.dim === 3) {
      // empty space in 3D belongs to the orbit controls; a plain click still clears the selection
      this.gesture = { kind: 'click', start: at, shift: e.shiftKey, place: false };
      return false;
    }
    this.gesture = { kind: 'box', start: at, shift: e.shiftKey, rect: null };
    return true;
  }

  move(e: ViewportPointer, claimed: boolean): void {
    const g = this.gesture;
    if (!g) this.hover({ x: e.clientX, y: e.clientY });
    if (!g || !claimed) return;
    const at = { x: e.clientX, y: e.clientY };
    const far = Math.hypot(at.x - g.start.x, at.y - g.start.y) > CLICK_SLOP_PX;
    if (g.kind === 'particles' && (far || g.drag)) {
      const world = this.view.clientToPlane(at.x, at.y);
      if (!world) return;
      g.drag ??= ParticleDrag.begin(this.doc, g.keys);
      const offset = world.map((x, i) => x - g.startWorld[i]);
      const step = this.options.snap?.active;
      // the grabbed particle lands on the grid; the rest of the selection keeps its offsets
      const wanted = step ? snappedOffset(g.anchor, offset, step, 2) : offset;
      const kept = clampOffset(g.from, wanted, this.doc.scene.bounds);
      if (clamped(wanted, kept)) this.metBox(g);
      g.drag.moveBy(kept);
    } else if (g.kind === 'handle' && (far || g.drag)) {
      const world = this.view.clientToPlane(at.x, at.y);
      if (!world) return;
      g.drag ??= ControlPointDrag.begin(this.doc, g.key, g.index);
      const element = this.doc.element(g.key);
      const old = element.type === 'curve' ? element.controlPoints[g.index] : world;
      // 3D: keep the point's own depth, move it in its plane
      const onPlane = this.snapped(world);
      const wanted = this.view.dim === 3 ? [onPlane[0], onPlane[1], old[2] ?? 0] : onPlane;
      const kept = clampPoint(wanted, this.doc.scene.bounds);
      if (clamped(wanted, kept)) this.metBox(g);
      g.drag.moveTo(kept);
    } else if (g.kind === 'box' && far) {
      g.rect = rectFromCorners(g.start, at);
      this.events.emit('box', { rect: g.rect });
    }
  }

  up(e: ViewportPointer, _claimed?: boolean): void {
    const g = this.gesture;
    this.gesture = null;
    if (!g) return;
    const at = { x: e.clientX, y: e.clientY };
    const click = Math.hypot(at.x - g.start.x, at.y - g.start.y) <= CLICK_SLOP_PX;
    switch (g.kind) {
      case 'click':
        if (!click) return;
        if (g.place) this.clickTool(at);
        else if (!g.shift) this.doc.clearSelection();
        return;
      case 'particles':
      case 'handle':
        g.drag?.end(this.history);
        return;
      case 'box': {
        this.events.emit('box', { rect: null });
        if (!g.rect) {
          if (!g.shift) this.doc.clearSelection();
          return;
        }
        const keys = this.doc.state.particleKeys;
        const inside = indicesInRect(
          this.doc.scene.particles.map((p) => this.screen(p.position)),
          g.rect,
        ).map((i) => keys[i]);
        if (g.shift)
          this.doc.select({
            particles: [...this.doc.selection.particles, ...inside],
            elements: this.doc.selection.elements,
          });
        else this.doc.select({ particles: inside });
        return;
      }
    }
  }

  /** A drag met the box: say so once per drag. */
  private metBox(g: { met: boolean }): void {
    if (g.met) return;
    g.met = true;
    this.events.emit('hint', { message: CLAMP_HINT, warning: true });
  }

  /** The pointer left the view: nothing is hovered (a gesture keeps its own state). */
  leave(): void {
    if (this.gesture || this.hovered === null) return;
    this.hovered = null;
    this.events.emit('hover', { index: null });
  }

  /** The particle under the pointer (its glyphs are drawn in full where they are thinned). */
  private hover(at: ScreenPoint): void {
    const hit = nearestWithin(
      this.doc.scene.particles.map((p) => this.screen(p.position)),
      at,
      PICK_RADIUS_PX,
    );
    const index = hit >= 0 ? hit : null;
    if (index === this.hovered) return;
    this.hovered = index;
    this.events.emit('hover', { index });
  }

  /** x and y of a plane point on the grid when snapping is on (z, the drawing plane, is kept). */
  private snapped(world: number[]): number[] {
    const step = this.options.snap?.active;
    return step ? snapPoint(world, step, 2) : world;
  }

  private clickTool(at: ScreenPoint): void {
    const raw = this.view.clientToPlane(at.x, at.y);
    if (!raw) return;
    const { min, max } = this.doc.scene.bounds;
    if (!raw.every((x, i) => x >= min[i] && x <= max[i])) {
      const box = min.map((lo, i) => `${'xyz'[i]} ${lo}…${max[i]}`).join(', ');
      this.events.emit('hint', { message: `Click inside the box (${box}).` });
      return;
    }
    // a snapped point stays inside the box the click was in
    const world = this.snapped(raw).map((x, i) => Math.min(max[i], Math.max(min[i], x)));
    if (this.current === 'add') {
      const make = this.options.newParticle ?? defaultParticle;
      const command = new AddParticleCommand(this.doc, make(world, this.doc.scene.dim));
      this.history.execute(command);
      this.doc.select({ particles: [command.key] });
    } else if (this.current === 'curve') {
      this.draftPoints = [...this.draftPoints, world];
      this.events.emit('draft', { points: this.draftPoints });
    } else if (this.current === 'smoke') {
      this.events.emit('puff', { position: world });
    }
  }

  private pickHandle(at: ScreenPoint): { key: string; index: number } | null {
    const { elements } = this.doc.scene;
    const keys = this.doc.state.elementKeys;
    const items: { key: string; index: number; p: ScreenPoint }[] = [];
    elements.forEach((el, i) => {
      if (el.type === 'curve')
        el.controlPoints.forEach((cp, index) =>
          items.push({ key: keys[i], index, p: this.screen(cp) }),
        );
    });
    const hit = nearestWithin(
      items.map((it) => it.p),
      at,
      PICK_RADIUS_PX,
    );
    return hit >= 0 ? { key: items[hit].key, index: items[hit].index } : null;
  }

  private screen(p: readonly number[]): ScreenPoint {
    const [x, y] = this.view.worldToClient(p);
    return { x, y };
  }
}
