/**
 * The host functions model/ uses that JavaScript itself does not define: browsers and Node both
 * have them, and model/tsconfig.json checks model/ against the ES library alone (no DOM, no
 * Node), so they are typed here once.
 */
interface Host {
  structuredClone<T>(value: T): T;
  setTimeout(callback: () => void, ms: number): unknown;
  clearTimeout(handle: unknown): void;
}

export const host = globalThis as unknown as Host;

/** A deep copy of plain data (the host's structuredClone). */
export const structuredClone = <T>(value: T): T => host.structuredClone(value);
