/**
 * Whether WebGL runs on a CPU rasteriser (SwiftShader, llvmpipe: headless browsers, VMs).
 * There multisampling roughly doubles the cost of a frame, which the slider-to-picture
 * latency pays directly, so the views switch antialiasing off.
 */
let answer: boolean | undefined;

export function isSoftwareRenderer(): boolean {
  if (answer !== undefined) return answer;
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl?.getExtension('WEBGL_debug_renderer_info');
  const renderer = gl && info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  answer = /swiftshader|llvmpipe|software/i.test(renderer);
  return answer;
}
