/**
 * How the flow is drawn (the Flow view panel): the streamlines' colouring, moving dashes and
 * their animation, the scalar slice, the tracers' trails and the 3D depth cue. A preference of
 * the user, not of the scene: kept across scenes and reloads in a Storage-like store under its
 * own key as JSON (beside model/viewSettings.ts's); a stored value that is not understood falls
 * back to its default.
 */
import type { StorageLike } from './autosave';
import { Emitter } from './emitter';
import { LINE_COLORINGS, type LineColoring, SLICE_SCALARS, type SliceScalar } from './flowScalars';

export const FLOW_VIEW_KEY = 'jetfield.flowView';

export interface FlowViewState {
  readonly coloring: LineColoring;
  /** Dashes along the lines that show the direction of u. */
  readonly dashes: boolean;
  /** The dashes move downstream while the page is idle. */
  readonly animate: boolean;
  readonly slice: SliceScalar;
  /** The tracer dots leave trails. */
  readonly trails: boolean;
  /** 3D: lines fade toward the background with distance. */
  readonly depthCue: boolean;
}

/**
 * The defaults: the dashes move downstream while the page is idle (view/flowView.ts runs the
 * animation only while the tab is visible, lines are drawn and no pointer is pressed, at a
 * lower frame rate on a software rasteriser, and holds it on a page left alone until the pointer
 * moves; "animate dashes" in the panel stops it).
 */
export const DEFAULT_FLOW_VIEW: FlowViewState = {
  coloring: 'speed',
  dashes: true,
  animate: true,
  slice: 'off',
  trails: true,
  depthCue: true,
};

type Check = (value: unknown) => boolean;
const isBoolean: Check = (v) => typeof v === 'boolean';
const oneOf =
  (choices: readonly string[]): Check =>
  (v) =>
    typeof v === 'string' && choices.includes(v);

const CHECKS: Readonly<Record<keyof FlowViewState, Check>> = {
  coloring: oneOf(LINE_COLORINGS),
  dashes: isBoolean,
  animate: isBoolean,
  slice: oneOf(SLICE_SCALARS),
  trails: isBoolean,
  depthCue: isBoolean,
};

export interface FlowViewEvents {
  changed: FlowViewState;
}

export class FlowViewSettings {
  readonly events = new Emitter<FlowViewEvents>();
  private current: FlowViewState;

  constructor(
    private readonly storage: StorageLike | null,
    private readonly key: string = FLOW_VIEW_KEY,
  ) {
    const stored = this.read();
    const state: Record<string, unknown> = { ...DEFAULT_FLOW_VIEW };
    for (const name of Object.keys(CHECKS) as (keyof FlowViewState)[])
      if (stored && CHECKS[name](stored[name])) state[name] = stored[name];
    this.current = state as unknown as FlowViewState;
  }

  get state(): FlowViewState {
    return this.current;
  }

  /** Change some settings; a value of the wrong kind is refused with its name and value. */
  set(change: Partial<FlowViewState>): void {
    for (const [name, value] of Object.entries(change)) {
      const check = CHECKS[name as keyof FlowViewState];
      if (!check) throw new RangeError(`unknown flow view setting ${JSON.stringify(name)}`);
      if (!check(value))
        throw new RangeError(`flow view ${name} cannot be ${JSON.stringify(value)}`);
    }
    const next = { ...this.current, ...change };
    const names = Object.keys(CHECKS) as (keyof FlowViewState)[];
    if (names.every((n) => next[n] === this.current[n])) return;
    this.current = next;
    this.write();
    this.events.emit('changed', next);
  }

  private read(): Record<string, unknown> | null {
    try {
      const text = this.storage?.getItem(this.key);
      const value: unknown = text ? JSON.parse(text) : null;
      return value && typeof value === 'object' ? (value as Record<string, unknown>) : null;
    } catch {
      return null; // unreadable or not JSON: defaults
    }
  }

  private write(): void {
    try {
      this.storage?.setItem(this.key, JSON.stringify(this.current));
    } catch {
      // storage full or blocked: the settings still apply for this page
    }
  }
}
