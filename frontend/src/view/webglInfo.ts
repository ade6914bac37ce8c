/** What WebGL runs on, read once before the editor's renderer is made. */

const SOFTWARE = /swiftshader|llvmpipe|softpipe|software/i;

/** The unmasked WebGL renderer string ('' when WebGL or the debug extension is missing). */
export function webglRendererName(doc: Document = document): string {
  const canvas = doc.createElement('canvas');
  const gl = (canvas.getContext('webgl2') ??
    canvas.getContext('webgl')) as WebGLRenderingContext | null;
  if (!gl) return '';
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(
    info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
  );
  gl.getExtension('WEBGL_lose_context')?.loseContext(); // give the probe context back now
  return name;
}

/**
 * Whether `name` is a CPU rasteriser (SwiftShader, Mesa llvmpipe), where 4x MSAA costs a frame's
 * worth of time.
 */
export function isSoftwareRenderer(name: string): boolean {
  return SOFTWARE.test(name);
}
