/**
 * The participant's machine: what a protocol requires of it (`environment`, schema below),
 * what the browser reports (`measureEnvironment`), and the verdict (`checkEnvironment`, pure, so
 * every rule is unit-tested without a browser). The pre-flight screen (preflight-screen.ts)
 * runs this before consent and before the large downloads; jsPsych's browser-check plugin is
 * the model.
 */
import { isSoftwareRendererName, webglRenderer } from '../viewer/software-renderer.ts';
import type { SchemaType } from './schema-type.ts';

export const ENVIRONMENT_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  description: 'What the participant\'s browser must offer; checked on one pre-flight screen before consent (README "Pre-flight").',
  properties: {
    softwareRenderer: {
      enum: ['refuse', 'warn', 'allow'],
      default: 'allow',
      description: 'WebGL on a CPU rasteriser (SwiftShader, llvmpipe): motion may stutter.',
    },
    minWindow: {
      type: 'object',
      additionalProperties: false,
      required: ['width', 'height'],
      properties: { width: { type: 'integer', minimum: 1 }, height: { type: 'integer', minimum: 1 } },
      description: 'Smallest browser window, in CSS px.',
    },
    refreshHz: {
      type: 'object',
      additionalProperties: false,
      required: ['min', 'max'],
      properties: { min: { type: 'number', minimum: 1 }, max: { type: 'number', minimum: 1 } },
      description: 'Display refresh rate measured with requestAnimationFrame over at least 1 s.',
    },
    mobile: { enum: ['refuse', 'allow'], default: 'allow', description: 'Phones, tablets and other touch-only devices.' },
    fullscreen: {
      enum: ['require', 'request', 'off'],
      default: 'off',
      description: 'require: the study runs only in fullscreen; request: asked for, not enforced.',
    },
    pauseOutsideFullscreen: {
      type: 'boolean',
      default: false,
      description: 'Pause the trials with a message while the participant is out of fullscreen.',
    },
    returnUrl: {
      type: 'string',
      pattern: '^https?://',
      description: 'Shown to a refused participant to return the study (e.g. Prolific); {PARAM} placeholders are filled from recruitment params.',
    },
  },
} as const;

export type EnvironmentRequirements = SchemaType<typeof ENVIRONMENT_SCHEMA>;

/** What every session records once (its `environment` event). */
export interface EnvironmentReport {
  userAgent: string;
  viewport: { width: number; height: number };
  screen: { width: number; height: number };
  devicePixelRatio: number;
  webgl2: boolean;
  /** UNMASKED_RENDERER_WEBGL where the browser tells it, else RENDERER; null without WebGL2. */
  renderer: string | null;
  softwareRenderer: boolean;
  /** Median frame rate over the measurement; null when frames never came (a hidden tab). */
  refreshHz: number | null;
  /** No fine pointer and touch input, or a mobile user agent. */
  mobile: boolean;
  fullscreenAvailable: boolean;
}

export type PreflightCode = 'no-webgl2' | 'software-renderer' | 'window-too-small' | 'refresh-rate' | 'mobile-device' | 'fullscreen-unavailable';

export interface PreflightFinding {
  code: PreflightCode;
  /** Values for the message's placeholders (strings.ts). */
  values: Record<string, string>;
}

export interface PreflightVerdict {
  refusals: PreflightFinding[];
  warnings: PreflightFinding[];
}

/** How long the refresh rate is measured; the issue asks for at least a second. */
export const REFRESH_MEASURE_MS = 1000;

/**
 * The verdict on `report`. WebGL2 is always required (the stimuli are drawn with it); the rest
 * only as the protocol asks. Fullscreen `require` refuses only where the browser has no
 * fullscreen at all; whether the participant actually enters it is checked when they continue.
 */
export function checkEnvironment(required: EnvironmentRequirements, report: EnvironmentReport): PreflightVerdict {
  const refusals: PreflightFinding[] = [];
  const warnings: PreflightFinding[] = [];
  if (!report.webgl2) refusals.push({ code: 'no-webgl2', values: {} });
  if (report.webgl2 && report.softwareRenderer && required.softwareRenderer !== 'allow') {
    (required.softwareRenderer === 'refuse' ? refusals : warnings).push({ code: 'software-renderer', values: { renderer: report.renderer ?? '' } });
  }
  const min = required.minWindow;
  if (min !== undefined && (report.viewport.width < min.width || report.viewport.height < min.height)) {
    refusals.push({
      code: 'window-too-small',
      values: { width: String(min.width), height: String(min.height), actualWidth: String(report.viewport.width), actualHeight: String(report.viewport.height) },
    });
  }
  const hz = required.refreshHz;
  if (hz !== undefined && (report.refreshHz === null || report.refreshHz < hz.min || report.refreshHz > hz.max)) {
    refusals.push({
      code: 'refresh-rate',
      values: { min: String(hz.min), max: String(hz.max), actual: report.refreshHz === null ? '?' : report.refreshHz.toFixed(0) },
    });
  }
  if (report.mobile && required.mobile === 'refuse') refusals.push({ code: 'mobile-device', values: {} });
  if (!report.fullscreenAvailable && required.fullscreen === 'require') refusals.push({ code: 'fullscreen-unavailable', values: {} });
  return { refusals, warnings };
}

/** Median rate of `requestAnimationFrame` callbacks over at least `durationMs`. */
export function measureRefreshHz(win: Window, durationMs = REFRESH_MEASURE_MS): Promise<number | null> {
  return new Promise((resolve) => {
    const stamps: number[] = [];
    const startedAt = performance.now();
    // A hidden tab gets no frames at all: give up after three times the duration.
    const giveUp = setTimeout(() => resolve(medianRate(stamps)), 3 * durationMs);
    const frame = (now: number) => {
      stamps.push(now);
      if (now - startedAt >= durationMs && stamps.length >= 3) {
        clearTimeout(giveUp);
        resolve(medianRate(stamps));
      } else {
        win.requestAnimationFrame(frame);
      }
    };
    win.requestAnimationFrame(frame);
  });
}

function medianRate(stamps: readonly number[]): number | null {
  if (stamps.length < 3) return null;
  const intervals = stamps.slice(1).map((t, i) => t - stamps[i]).sort((a, b) => a - b);
  const median = intervals[Math.floor(intervals.length / 2)];
  return median > 0 ? 1000 / median : null;
}

function isMobile(win: Window): boolean {
  const nav = win.navigator as Navigator & { userAgentData?: { mobile?: boolean } };
  if (nav.userAgentData?.mobile === true) return true;
  if (/Android|iPhone|iPad|iPod|Mobile/i.test(nav.userAgent)) return true;
  // iPadOS reports a desktop user agent: touch without any fine pointer gives it away.
  return nav.maxTouchPoints > 0 && !win.matchMedia('(any-pointer: fine)').matches;
}

export async function measureEnvironment(win: Window): Promise<EnvironmentReport> {
  const { webgl2, renderer } = webglRenderer();
  return {
    userAgent: win.navigator.userAgent,
    viewport: { width: win.innerWidth, height: win.innerHeight },
    screen: { width: win.screen.width, height: win.screen.height },
    devicePixelRatio: win.devicePixelRatio,
    webgl2,
    renderer,
    softwareRenderer: renderer !== null && isSoftwareRendererName(renderer),
    refreshHz: await measureRefreshHz(win),
    mobile: isMobile(win),
    fullscreenAvailable: win.document.fullscreenEnabled,
  };
}
