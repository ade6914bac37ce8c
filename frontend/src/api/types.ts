/** Shapes of the live session's results (session client, views, test hook). */

/** One streamline: `points` is (k, d), `speeds` is (k,). */
export interface Polyline {
  points: number[][];
  speeds: number[];
}

export interface StreamlinesResult {
  lines: Polyline[];
  warnings: string[];
  solve: Record<string, unknown> | null;
}

export interface ErrorDetail {
  /** JSON pointer into the request body, "" for the request as a whole. */
  path: string;
  message: string;
}
