/**
 * The test-automation hook (dev and test builds only, with `&automation=1`; a production build
 * never imports this module): `window.__studyAutomation.currentTrial()` and `.state()`.
 * The contract is documented in README.md ("Study test automation").
 */
import type { LiveTrial } from './study-app.ts';
import type { StudySession } from './study-session.ts';
import type { UploadSender, UploadStatus } from './upload-sender.ts';

export interface AutomationTrial {
  /** Position among all answered trials, training included (0-based); unique per session. */
  index: number;
  id: string;
  block: string;
  kind: string;
  procedure: string;
  clip: string;
  track: string | null;
  level: number;
  knobValue: number;
  referenceSide: string | null;
  /** True once the response controls are enabled. */
  ready: boolean;
}

export interface StudyAutomation {
  currentTrial(): AutomationTrial | null;
  state(): {
    phase: string;
    trialsDone: number;
    thresholdEstimates: Record<string, number | null>;
    /** The results upload (null when this site has no receiver). */
    upload: UploadStatus | null;
  };
}

export function installAutomation(target: Window, session: StudySession, live: () => LiveTrial | null, sender: UploadSender | null): void {
  const api: StudyAutomation = {
    currentTrial() {
      const current = live();
      if (current === null) return null;
      const t = current.trial;
      return {
        index: current.sequence,
        id: t.id,
        block: t.block,
        kind: t.kind,
        procedure: t.procedure,
        clip: t.clip,
        track: t.track,
        level: t.level,
        knobValue: t.knobValue,
        referenceSide: t.referenceSide,
        ready: current.ready,
      };
    },
    state() {
      return { phase: session.phase, trialsDone: session.record.answered, thresholdEstimates: session.thresholds(), upload: sender?.current() ?? null };
    },
  };
  (target as Window & { __studyAutomation?: StudyAutomation }).__studyAutomation = api;
}
