/**
 * The pre-flight screen: before consent and before the large downloads, the participant's
 * machine is measured (about a second, for the refresh rate) and checked against the
 * protocol's `environment`. A refusal says why and what to do, and offers the protocol's
 * return link; a pass lists the checks and waits for Continue, which also enters fullscreen
 * when the protocol asks for it. A protocol without `environment` only needs WebGL2, and its
 * participants see this screen only when that is missing.
 */
import { button, el } from './dom.ts';
import {
  checkEnvironment,
  measureEnvironment,
  type EnvironmentReport,
  type EnvironmentRequirements,
  type PreflightFinding,
  type PreflightVerdict,
} from './environment.ts';
import { fill, type StringKey, type StudyStrings } from './strings.ts';

/** What a protocol without an `environment` block requires (the schema's defaults). */
export const NO_REQUIREMENTS: EnvironmentRequirements = { softwareRenderer: 'allow', mobile: 'allow', fullscreen: 'off', pauseOutsideFullscreen: false };

export interface PreflightContext {
  document: Document;
  root: HTMLElement;
  /** Absent: the protocol has no `environment` block. */
  requirements: EnvironmentRequirements | undefined;
  strings: StudyStrings;
  /** The protocol's return URL with its placeholders filled, if any. */
  returnUrl: string | undefined;
  /** Stores the refusal (and hands it to the receiver) before the refusal is shown. */
  refused(reasons: string[], report: EnvironmentReport): Promise<void>;
}

export interface PreflightPass {
  report: EnvironmentReport;
  verdict: PreflightVerdict;
}

/** Resolves when the participant may go on; a refused participant stays on the refusal (never resolves). */
export async function runPreflight(ctx: PreflightContext): Promise<PreflightPass> {
  const { document: d, root, strings } = ctx;
  const required = ctx.requirements ?? NO_REQUIREMENTS;
  root.replaceChildren(card(d, strings.preflightTitle, [el(d, 'p', { className: 'muted', testId: 'preflight-measuring', text: strings.preflightMeasuring })]));
  const report = await measureEnvironment(d.defaultView!);
  const verdict = checkEnvironment(required, report);
  if (verdict.refusals.length > 0) return refuse(ctx, verdict.refusals, report);
  if (ctx.requirements === undefined && verdict.warnings.length === 0) return { report, verdict };
  return new Promise((resolve) => {
    const warnings = verdict.warnings.map((w) => el(d, 'p', { className: 'warning', testId: `preflight-warning-${w.code}`, text: message(strings, 'warned', w) }));
    const fullscreenNote = required.fullscreen === 'require' ? strings.preflightFullscreen : required.fullscreen === 'request' ? strings.preflightFullscreenRequest : null;
    const proceed = button(d, strings.continue, 'preflight-continue', () => {
      void enterFullscreen(d, required).then((entered) => {
        if (entered || required.fullscreen !== 'require') resolve({ report, verdict });
        else void refuse(ctx, [{ code: 'fullscreen-declined', values: {} }], report, proceed);
      });
    });
    root.replaceChildren(card(d, strings.preflightTitle, [
      el(d, 'ul', { className: 'checks', testId: 'preflight-checks' }, checkLines(strings, required).map((text) => el(d, 'li', { text: `✓ ${text}` }))),
      el(d, 'p', { testId: 'preflight-passed', text: strings.preflightPassed }),
      ...warnings,
      fullscreenNote === null ? null : el(d, 'p', { className: 'muted', text: fullscreenNote }),
      el(d, 'div', { className: 'controls' }, [proceed]),
    ]));
  });
}

/** A finding the pre-flight itself adds: fullscreen `require` asked for and not entered. */
type Finding = PreflightFinding | { code: 'fullscreen-declined'; values: Record<string, string> };

/** Shows the refusal (`retry`: a control that may still succeed, kept on screen) once it is stored. */
async function refuse(ctx: PreflightContext, findings: Finding[], report: EnvironmentReport, retry?: HTMLElement): Promise<never> {
  const { document: d, strings } = ctx;
  const reasons = findings.map((f) => f.code);
  // Logging must not stand between the participant and the explanation.
  await ctx.refused(reasons, report).catch(() => undefined);
  const returnLine = ctx.returnUrl === undefined ? null : el(d, 'p', {}, [
    d.createTextNode(fill(strings.preflightReturn, { url: '' })),
    el(d, 'a', { testId: 'preflight-return', text: ctx.returnUrl, attrs: { href: ctx.returnUrl, rel: 'noopener' } }),
  ]);
  const refusal = el(d, 'div', { testId: 'preflight-refused', attrs: { 'data-reason': reasons.join(' ') } }, findings.map((f) => el(d, 'p', { className: 'error', text: message(strings, 'refused', f) })));
  ctx.root.replaceChildren(card(d, strings.preflightRefusedTitle, [refusal, returnLine, retry === undefined ? null : el(d, 'div', { className: 'controls' }, [retry])]));
  return new Promise<never>(() => undefined);
}

function message(strings: StudyStrings, prefix: 'refused' | 'warned', finding: Finding): string {
  return fill(strings[`${prefix}.${finding.code}` as StringKey], finding.values);
}

/** One line per requirement that was checked, in the participant's words. */
function checkLines(strings: StudyStrings, required: EnvironmentRequirements): string[] {
  const lines = [strings['check.webgl2']];
  if (required.softwareRenderer === 'refuse') lines.push(strings['check.renderer']);
  if (required.minWindow !== undefined) lines.push(fill(strings['check.window'], required.minWindow));
  if (required.refreshHz !== undefined) lines.push(fill(strings['check.refresh'], required.refreshHz));
  if (required.mobile === 'refuse') lines.push(strings['check.desktop']);
  if (required.fullscreen === 'require') lines.push(strings['check.fullscreen']);
  return lines;
}

/** Asks for fullscreen on Continue (a user gesture, as browsers require); true when the page is in fullscreen. */
async function enterFullscreen(d: Document, required: EnvironmentRequirements): Promise<boolean> {
  if (required.fullscreen === 'off') return false;
  if (d.fullscreenElement !== null) return true;
  try {
    await d.documentElement.requestFullscreen();
  } catch {
    return false;
  }
  return d.fullscreenElement !== null;
}

function card(d: Document, title: string, children: (Node | null)[]): HTMLElement {
  return el(d, 'div', { className: 'card', testId: 'preflight' }, [el(d, 'h1', { text: title }), ...children]);
}
