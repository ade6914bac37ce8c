/**
 * Read a frame file picked in the editor into the backdrop's model. NPZ frames are read in the
 * browser (model/npzArchive.ts, deflated members through DecompressionStream). VTI and VDB
 * frames are uploaded through /api/fields and their density read back from the server's
 * deformation preview at T = 0: in 2D one image (at most 256 a side), in 3D up to 16 z slices
 * (at most 48 a side) stacked into a coarse grid.
 */
import type { DeformationsClient } from '../../api/deformationsClient';
import type { JetfieldScene } from '../../model/generated/scene';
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
  server: Pick<DeformationsClient, 'uploadFrame' | 'preview'> | null,
  inflateRaw: InflateRaw = browserInflateRaw,
): Promise<SimulationFrame> {
  if (file.format !== 'npz') {
    if (!server)
      throw new Error(`${file.name}: ${file.format.toUpperCase()} frames need the server`);
    return readThroughServer(file, server);
  }
  try {
    return frameFromNpz(await readNpz(file.bytes, inflateRaw));
  } catch (error) {
    throw new Error(`${file.name}: ${(error as Error).message}`, { cause: error });
  }
}

/** Slices and pixels a side of a frame read back from the server. */
const SERVER_SLICES = 16;
const SERVER_PIXELS = { 2: 256, 3: 48 } as const;

async function readThroughServer(
  file: FrameFile,
  server: Pick<DeformationsClient, 'uploadFrame' | 'preview'>,
): Promise<SimulationFrame> {
  const field = await server.uploadFrame(file.bytes, file.format, file.name);
  const dim = field.dim === 3 ? 3 : 2;
  const scalars = field.scalars?.map((s) => s.name) ?? [];
  if (scalars.length === 0)
    throw new Error(`${file.name}: the frame holds no density or other scalar to show`);
  const shown = scalars.includes('density') ? 'density' : scalars[0];
  // T = 0 does not move anything: an empty scene of the frame's dimension is enough
  const scene = {
    schemaVersion: 1,
    dim,
    kernel: { a: 1 },
    bounds: { min: [...field.boundsMin], max: [...field.boundsMax] },
    particles: [],
    elements: [],
  } as unknown as JetfieldScene;
  const [nx, ny, nz] = field.resolution;
  const pixels = SERVER_PIXELS[dim];
  const resolution: [number, number] = [Math.min(nx, pixels), Math.min(ny, pixels)];
  const slices = dim === 3 ? Math.min(nz, SERVER_SLICES) : 1;
  const data = new Float32Array(resolution[0] * resolution[1] * slices);
  let min = [...field.boundsMin];
  let max = [...field.boundsMax];
  for (let k = 0; k < slices; k++) {
    const index = Math.floor(((k + 0.5) * nz) / slices);
    const where = dim === 3 ? { axis: 'z' as const, index } : {};
    const image = await server.preview({
      scene,
      field: field.id,
      time: 0,
      scalar: shown,
      resolution,
      ...where,
    });
    if (image.width !== resolution[0] || image.height !== resolution[1])
      throw new Error(`${file.name}: the server sent a ${image.width} x ${image.height} image`);
    data.set(image.values, k * image.values.length);
    min = [image.uRange[0], image.vRange[0], ...min.slice(2)];
    max = [image.uRange[1], image.vRange[1], ...max.slice(2)];
  }
  return {
    dim,
    resolution: field.resolution,
    hasVelocity: field.hasVelocity ?? true,
    scalars,
    shown,
    grid: { dim, shape: [resolution[0], resolution[1], slices], min, max, data },
  };
}
