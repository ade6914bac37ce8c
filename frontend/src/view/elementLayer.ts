import {
  BufferAttribute,
  BufferGeometry,
  CatmullRomCurve3,
  Color,
  Group,
  Line,
  LineBasicMaterial,
  LineDashedMaterial,
  Points,
  PointsMaterial,
  Vector3,
} from 'three';
import type { Element } from '../model/generated/scene';

const HANDLE = new Color(0xffd54f);
const HANDLE_SELECTED = new Color(0xffb020);

const v3 = (p: readonly number[]) => new Vector3(p[0], p[1], p[2] ?? 0);

/**
 * Points along a curve element's path (catmull-rom and bspline previewed as a centripetal spline).
 */
export function curvePath(
  points: readonly (readonly number[])[],
  spline: string,
  closed: boolean,
): Vector3[] {
  const vs = points.map(v3);
  if (spline === 'polyline' || vs.length < 3) return closed ? [...vs, vs[0]] : vs;
  return new CatmullRomCurve3(vs, closed, 'centripetal').getPoints(Math.max(32, 16 * vs.length));
}

/** Control points of curve elements (draggable handles), their paths, and the curve being drawn. */
export class ElementLayer {
  readonly object = new Group();
  private readonly pathMaterial = new LineBasicMaterial({
    color: 0xffd54f,
    transparent: true,
    opacity: 0.5,
  });
  private readonly draftMaterial = new LineDashedMaterial({
    color: 0xffd54f,
    dashSize: 0.1,
    gapSize: 0.08,
  });
  private readonly handleMaterial = new PointsMaterial({
    size: 10,
    sizeAttenuation: false,
    vertexColors: true,
    depthTest: false,
  });
  /** What the children draw now (set skips an unchanged call). */
  private shown: {
    elements: readonly Element[];
    selection: string;
    draft: readonly (readonly number[])[];
  } | null = null;

  constructor() {
    this.object.name = 'elements';
    this.object.renderOrder = 4;
  }

  /**
   * Draw these elements, `selected` highlighted, and the curve being drawn. The same elements
   * (a particle drag keeps the scene's element list), selection and draft again draw nothing
   * new: rebuilding every redraw made GPU buffers for each drag step and solve.
   */
  set(
    elements: readonly Element[],
    selected: ReadonlySet<number>,
    draft: readonly (readonly number[])[],
  ): void {
    const selection = [...selected].sort((a, b) => a - b).join(',');
    const shown = this.shown;
    if (
      shown &&
      shown.elements === elements &&
      shown.selection === selection &&
      (shown.draft === draft || (shown.draft.length === 0 && draft.length === 0))
    )
      return;
    this.shown = { elements, selection, draft };
    this.clear();
    elements.forEach((e, i) => {
      if (e.type !== 'curve') return;
      this.object.add(
        new Line(
          this.geometry(curvePath(e.controlPoints, e.spline ?? 'catmull-rom', e.closed ?? false)),
          this.pathMaterial,
        ),
      );
      const color = selected.has(i) ? HANDLE_SELECTED : HANDLE;
      this.object.add(this.handles(e.controlPoints.map(v3), color));
    });
    if (draft.length > 0) {
      const line = new Line(this.geometry(draft.map(v3)), this.draftMaterial);
      line.computeLineDistances();
      this.object.add(line, this.handles(draft.map(v3), HANDLE_SELECTED));
    }
  }

  private geometry(points: readonly Vector3[]): BufferGeometry {
    const g = new BufferGeometry();
    g.setAttribute(
      'position',
      new BufferAttribute(new Float32Array(points.flatMap((p) => [p.x, p.y, p.z])), 3),
    );
    return g;
  }

  private handles(points: readonly Vector3[], color: Color): Points {
    const g = this.geometry(points);
    g.setAttribute(
      'color',
      new BufferAttribute(new Float32Array(points.flatMap(() => [color.r, color.g, color.b])), 3),
    );
    const p = new Points(g, this.handleMaterial);
    p.frustumCulled = false;
    p.renderOrder = 5;
    return p;
  }

  private clear(): void {
    for (const child of [...this.object.children]) {
      (child as Line).geometry.dispose();
      this.object.remove(child);
    }
  }

  dispose(): void {
    this.clear();
    this.shown = null;
    for (const m of [this.pathMaterial, this.draftMaterial, this.handleMaterial]) m.dispose();
  }
}
