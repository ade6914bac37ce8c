/** Scenes and a scriptable fetch for the dialogs' tests. */
import type { JetfieldScene } from '../../src/model/generated/scene';

/** The minimal scene of shared/schema/share-url.md ("Test vector"). */
export const VECTOR_SCENE: JetfieldScene = {
  schemaVersion: 1,
  dim: 2,
  kernel: { a: 1 },
  bounds: { min: [-1, -1], max: [1, 1] },
  particles: [{ position: [0, 0], sigma: 0.3, order: 0, momentum: [1, 0] }],
  elements: [],
};

export function scene3d(): JetfieldScene {
  return {
    schemaVersion: 1,
    dim: 3,
    kernel: { a: 1 },
    bounds: { min: [-2, -1, -1], max: [2, 1, 1] },
    particles: [{ position: [0, 0, 0], sigma: 0.5, order: 0, momentum: [1, 0, 0] }],
    elements: [],
  };
}

/** A scene of `n` particles at pseudo-random positions (seeded LCG), which compresses badly. */
export function noisyScene(n: number, seed = 1): JetfieldScene {
  let state = seed;
  const next = () => {
    state = (state * 1103515245 + 12345) % 2147483648;
    return state / 2147483648;
  };
  const particles = Array.from({ length: n }, () => ({
    position: [next() * 2 - 1, next() * 2 - 1] as [number, number],
    sigma: 0.1 + next(),
    order: 0 as const,
    momentum: [next(), next()] as [number, number],
  }));
  return { ...VECTOR_SCENE, particles };
}

export const HOSTILE = '<img src=x onerror="window.__pwned=1"><script>window.__pwned=2</script>';

export function json(
  status: number,
  body: unknown,
  headers: Record<string, string> = {},
): Response {
  return new Response(status === 204 ? null : JSON.stringify(body), {
    status,
    headers: { 'Content-Type': 'application/json', ...headers },
  });
}

export interface Call {
  method: string;
  url: string;
  body: unknown;
  /** The Authorization header sent, or null. */
  authorization: string | null;
}

type Handler = (call: Call) => Response | Promise<Response>;

/** A fetch answering "METHOD /path" routes (query ignored for matching); unknown routes are 404. */
export function fakeServer(routes: Record<string, Handler>) {
  const calls: Call[] = [];
  const fetch = async (input: string, init: RequestInit = {}): Promise<Response> => {
    const method = (init.method ?? 'GET').toUpperCase();
    const body = typeof init.body === 'string' ? JSON.parse(init.body) : null;
    const authorization = new Headers(init.headers).get('Authorization');
    const call = { method, url: input, body, authorization };
    calls.push(call);
    const path = input.replace(/^https?:\/\/[^/]+/, '').split('?')[0];
    const handler = routes[`${method} ${path}`];
    if (handler === undefined)
      return json(404, { detail: { path: '', message: `no route ${method} ${path}` } });
    return handler(call);
  };
  return { calls, fetch };
}
