/**
 * Read a frame file picked in the editor into the backdrop's model: NPZ frames are read in the
 * browser (model/npzArchive.ts, deflated members through DecompressionStream). VTI and VDB
 * densities are not read in the browser; the server's deformation preview will give them.
 */
import { type InflateRaw, readNpz } from '../../model/npzArchive';
import { frameFromNpz, type SimulationFrame } from '../../model/simulationFrame';

export type FrameFormat = 'npz' | 'vti' | 'vdb';

/** The file a frame came from: kept for its export (uploaded through /api/fields). */
export interface FrameFile {
  readonly name: string;
  readonly format: FrameFormat;
  readonly bytes: Uint8Array;
}

export const FRAME_ACCEPT = '.npz,.vti,.vdb';

/** The format of a file by its name's extension, or null. */
export function frameFormatOf(name: string): FrameFormat | null {
  const ext = name.toLowerCase().split('.').pop();
  return ext === 'npz' || ext === 'vti' || ext === 'vdb' ? ext : null;
}

export const browserInflateRaw: InflateRaw = async (bytes) => {
  const copy = new Uint8Array(bytes); // a plain ArrayBuffer for the Blob
  const stream = new Blob([copy.buffer]).stream().pipeThrough(
    new DecompressionStream('deflate-raw'),
  );
  return new Uint8Array(await new Response(stream).arrayBuffer());
};

/** The backdrop frame of `file`; throws an Error naming what is wrong. */
export async function readFrameFile(
  file: FrameFile,
  inflateRaw: InflateRaw = browserInflateRaw,
): Promise<SimulationFrame> {
  if (file.format !== 'npz')
    throw new Error(
      `${file.name}: the backdrop reads NPZ frames in the browser; ` +
        `${file.format.toUpperCase()} frames need the server's deformation preview`,
    );
  try {
    return frameFromNpz(await readNpz(file.bytes, inflateRaw));
  } catch (error) {
    throw new Error(`${file.name}: ${(error as Error).message}`, { cause: error });
  }
}
