/** The pre-flight's verdict (environment.ts) and the protocol's strings (strings.ts), rule by rule. */
import { describe, expect, it } from 'vitest';
import { checkEnvironment, type EnvironmentReport, type EnvironmentRequirements } from '../../web/src/study/environment.ts';
import { validateProtocol } from '../../web/src/study/protocol.ts';
import { DEFAULT_STRINGS, fill, placeholderMismatches, studyStrings } from '../../web/src/study/strings.ts';
import { isSoftwareRendererName } from '../../web/src/viewer/software-renderer.ts';
import { loadProtocolFile } from '../e2e/study-helpers.ts';

const desktop: EnvironmentReport = {
  userAgent: 'Mozilla/5.0 (X11; Linux x86_64) Chrome/131.0',
  viewport: { width: 1400, height: 900 },
  screen: { width: 1920, height: 1080 },
  devicePixelRatio: 1,
  webgl2: true,
  renderer: 'ANGLE (NVIDIA GeForce RTX 3060)',
  softwareRenderer: false,
  refreshHz: 59.94,
  mobile: false,
  fullscreenAvailable: true,
};

const strict: EnvironmentRequirements = {
  softwareRenderer: 'refuse', minWindow: { width: 1024, height: 640 }, refreshHz: { min: 50, max: 250 },
  mobile: 'refuse', fullscreen: 'require', pauseOutsideFullscreen: true,
};

const codes = (required: EnvironmentRequirements, report: EnvironmentReport) => {
  const verdict = checkEnvironment(required, report);
  return { refusals: verdict.refusals.map((f) => f.code), warnings: verdict.warnings.map((f) => f.code) };
};

describe('pre-flight verdict', () => {
  it('a capable desktop passes every requirement', () => {
    expect(codes(strict, desktop)).toEqual({ refusals: [], warnings: [] });
  });

  it.each([
    ['no WebGL2', { webgl2: false, renderer: null }, ['no-webgl2']],
    ['a software renderer', { renderer: 'Google SwiftShader', softwareRenderer: true }, ['software-renderer']],
    ['a window one pixel too narrow', { viewport: { width: 1023, height: 900 } }, ['window-too-small']],
    ['a window one pixel too low', { viewport: { width: 1400, height: 639 } }, ['window-too-small']],
    ['30 Hz', { refreshHz: 30 }, ['refresh-rate']],
    ['no frames at all (hidden tab)', { refreshHz: null }, ['refresh-rate']],
    ['a phone', { mobile: true }, ['mobile-device']],
    ['no fullscreen', { fullscreenAvailable: false }, ['fullscreen-unavailable']],
    ['a small phone without fullscreen', { mobile: true, viewport: { width: 390, height: 844 }, fullscreenAvailable: false }, ['window-too-small', 'mobile-device', 'fullscreen-unavailable']],
  ] as const)('refuses %s with the right code', (_name, change, expected) => {
    expect(codes(strict, { ...desktop, ...change }).refusals).toEqual(expected);
  });

  it('names the sizes and rates in the refusal, for the message', () => {
    const [small] = checkEnvironment(strict, { ...desktop, viewport: { width: 800, height: 600 } }).refusals;
    expect(fill(DEFAULT_STRINGS['refused.window-too-small'], small.values)).toBe(
      'The browser window is 800 × 600; this study needs at least 1024 × 640. Enlarge or maximise the window, then reload this page.',
    );
    const [slow] = checkEnvironment(strict, { ...desktop, refreshHz: 29.97 }).refusals;
    expect(slow.values).toEqual({ min: '50', max: '250', actual: '30' });
  });

  it('warn and allow: a software renderer is a warning, or nothing; without requirements only WebGL2 counts', () => {
    const software = { ...desktop, renderer: 'llvmpipe (LLVM 15.0.6, 256 bits)', softwareRenderer: true };
    expect(codes({ ...strict, softwareRenderer: 'warn' }, software)).toEqual({ refusals: [], warnings: ['software-renderer'] });
    const none: EnvironmentRequirements = { softwareRenderer: 'allow', mobile: 'allow', fullscreen: 'off', pauseOutsideFullscreen: false };
    expect(codes(none, { ...software, mobile: true, refreshHz: 24, viewport: { width: 300, height: 200 }, fullscreenAvailable: false })).toEqual({ refusals: [], warnings: [] });
    expect(codes(none, { ...desktop, webgl2: false, renderer: null }).refusals).toEqual(['no-webgl2']);
  });

  it('knows software rasterisers by their renderer strings', () => {
    for (const name of ['Google SwiftShader', 'ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero)), SwiftShader driver)', 'llvmpipe (LLVM 15.0.6, 256 bits)', 'Microsoft Basic Render Driver software']) {
      expect(isSoftwareRendererName(name)).toBe(true);
    }
    for (const name of ['ANGLE (Intel, Mesa Intel(R) UHD Graphics 620)', 'Apple M2', 'AMD Radeon Pro 5500M']) expect(isSoftwareRendererName(name)).toBe(false);
  });
});

describe('protocol environment and strings', () => {
  const base = loadProtocolFile('test/2afc-fast.json');

  it('the shipped thesis protocols ask for a desktop, 1024 × 640, and request fullscreen', () => {
    for (const file of ['2afc-staircase-et.json', '2afc-staircase-et-limb-scaling.json', 'dscqs-spiht.json', 'rating-wavelet.json', 'crowd-distance.json']) {
      expect(loadProtocolFile(file).environment, file).toMatchObject({ mobile: 'refuse', minWindow: { width: 1024, height: 640 }, fullscreen: 'request' });
    }
  });

  it('refuses unknown requirement values, an upside-down refresh range, unknown string keys and dropped placeholders', () => {
    const errors = (over: Record<string, unknown>) => {
      const result = validateProtocol({ ...base, ...over });
      return result.ok ? [] : result.errors;
    };
    expect(errors({ environment: { mobile: 'maybe' } })).toEqual(['environment.mobile: must be one of "refuse", "allow"']);
    expect(errors({ environment: { refreshHz: { min: 120, max: 60 } } })).toEqual(['environment.refreshHz.min: must not exceed max']);
    expect(errors({ strings: { nextt: 'Weiter' } })).toEqual(['strings: unknown field "nextt"']);
    expect(errors({ strings: { trialProgress: 'Durchgang {n}' } })).toEqual(['strings.trialProgress: uses {n}, the default uses {n} {total}']);
    expect(errors({ strings: { next: 'Weiter', trialProgress: 'Durchgang {n} von {total}' } })).toEqual([]);
  });

  it('overrides replace the defaults key by key and keep the rest', () => {
    const strings = studyStrings({ next: 'Weiter' });
    expect(strings.next).toBe('Weiter');
    expect(strings.start).toBe(DEFAULT_STRINGS.start);
    expect(placeholderMismatches({ sendPending: '{pending} offen ({error})' })).toEqual([]);
    expect(fill('{a} and {b}', { a: 1 })).toBe('1 and {b}');
  });
});
