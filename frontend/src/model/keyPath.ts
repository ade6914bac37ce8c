/**
 * Immutable updates by key path: `setIn(obj, ['elements', 0, 'sigma', 'start'], 0.4)` returns a
 * new object sharing every untouched branch with the old one; the old one is never modified.
 */
export type KeyPath = readonly (string | number)[];

/** The value at `path` (undefined when a step is missing). */
export function getIn(value: unknown, path: KeyPath): unknown {
  let current = value;
  for (const key of path) {
    if (current === null || typeof current !== 'object') return undefined;
    current = (current as Record<string | number, unknown>)[key];
  }
  return current;
}

function checkKey(container: unknown, key: string | number, path: KeyPath): void {
  if (Array.isArray(container)) {
    if (typeof key !== 'number' || !Number.isInteger(key) || key < 0 || key > container.length) {
      throw new RangeError(
        `key path ${JSON.stringify(path)}: index ${JSON.stringify(key)} is out of range ` +
          `0..${container.length}`,
      );
    }
  } else if (typeof key !== 'string') {
    throw new RangeError(`key path ${JSON.stringify(path)}: ${key} is not an object key`);
  }
}

/**
 * A copy of `value` with `path` set to `next`; `next === undefined` deletes an object key
 * (array items cannot be deleted this way). Missing intermediate objects are created.
 */
export function setIn<T>(value: T, path: KeyPath, next: unknown): T {
  if (path.length === 0) return next as T;
  const [key, ...rest] = path;
  const container: unknown = value === undefined ? {} : value;
  if (container === null || typeof container !== 'object') {
    throw new RangeError(
      `key path ${JSON.stringify(path)}: cannot step into ${JSON.stringify(container)}`,
    );
  }
  checkKey(container, key, path);
  const child = (container as Record<string | number, unknown>)[key];
  const updated = rest.length === 0 ? next : setIn(child, rest, next);
  if (Array.isArray(container)) {
    if (updated === undefined)
      throw new RangeError(`key path ${JSON.stringify(path)}: cannot delete an array item`);
    const copy = container.slice();
    copy[key as number] = updated;
    return copy as T;
  }
  const copy: Record<string, unknown> = { ...(container as Record<string, unknown>) };
  if (updated === undefined) delete copy[key as string];
  else copy[key as string] = updated;
  return copy as T;
}

/** A deep copy of plain JSON data. */
export function cloneJson<T>(value: T): T {
  return value === undefined ? value : (JSON.parse(JSON.stringify(value)) as T);
}

/** Whether two plain JSON values are equal. */
export function jsonEqual(a: unknown, b: unknown): boolean {
  if (a === b) return true;
  if (typeof a !== 'object' || typeof b !== 'object' || a === null || b === null) return false;
  if (Array.isArray(a) !== Array.isArray(b)) return false;
  const ka = Object.keys(a);
  const kb = Object.keys(b);
  if (ka.length !== kb.length) return false;
  return ka.every((k) =>
    jsonEqual((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k]),
  );
}
