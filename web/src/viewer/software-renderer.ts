/**
 * Which WebGL2 renderer draws the page, and whether it is a CPU rasteriser (SwiftShader,
 * llvmpipe: headless browsers, VMs). There multisampling roughly doubles the cost of a frame,
 * which the slider-to-picture latency pays directly, so the views switch antialiasing off; the
 * study's pre-flight (study/environment.ts) records the renderer and may refuse a software one.
 */
export interface WebglRenderer {
  webgl2: boolean;
  /** UNMASKED_RENDERER_WEBGL where the browser tells it, else RENDERER; null without WebGL2. */
  renderer: string | null;
}

let probed: WebglRenderer | undefined;

/** Asked once per page: a throwaway context, lost at once. */
export function webglRenderer(): WebglRenderer {
  if (probed !== undefined) return probed;
  const gl = document.createElement('canvas').getContext('webgl2');
  if (gl === null) return (probed = { webgl2: false, renderer: null });
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const renderer = String(gl.getParameter(info === null ? gl.RENDERER : info.UNMASKED_RENDERER_WEBGL));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return (probed = { webgl2: true, renderer });
}

/** Software rasterisers by the names their drivers report. */
export function isSoftwareRendererName(renderer: string): boolean {
  return /swiftshader|llvmpipe|softpipe|software/i.test(renderer);
}

export function isSoftwareRenderer(): boolean {
  const { renderer } = webglRenderer();
  return renderer !== null && isSoftwareRendererName(renderer);
}
