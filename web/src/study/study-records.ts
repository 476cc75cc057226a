/** What a session stores: its state (one record) and one flat record per answered trial. */
import type { AssignmentMethod } from './conditions.ts';
import type { EnvironmentReport } from './environment.ts';
import type { PlanState, TrialBlock } from './trial-plan.ts';

/** `next-part`: a part of a protocol with parts has ended and another follows (conditions.ts). */
export type Phase = 'consent' | 'instructions' | 'training' | 'trials' | 'break' | 'next-part' | 'debrief' | 'completion';

export interface SessionRecord {
  /** `<protocol id>/<participant id>`: the same link resumes the same session. */
  sessionKey: string;
  /** Random per browser session; names it to a results receiver (upload-wire.ts). */
  sessionId: string;
  /** Random secret that proves to the receiver that a batch comes from this session; never exported. */
  writeKey: string;
  protocolId: string;
  protocolHash: string;
  participant: string;
  recruitment: Record<string, string>;
  createdAt: string;
  updatedAt: string;
  phase: Phase;
  instructionPage: number;
  plan: PlanState;
  /** Trials answered so far, training included; the next record's sequence number. */
  answered: number;
  /** When the first test trial was answered (ms since epoch); the time cap counts from here. */
  testStartedMs: number | null;
  /** The machine as the first passed pre-flight measured it (environment.ts); absent before that. */
  environment?: EnvironmentReport;
  /** The condition group (conditions.ts), assigned when consent is given; absent without conditions. */
  condition?: string;
  assignment?: AssignmentMethod;
  /** CSS px per cm, from the credit-card calibration (calibration-screen.ts), once per session. */
  pxPerCm?: number;
  /** In a protocol with parts: the position (0-based) in the order `condition` of the part being run. */
  partIndex?: number;
}

/** Where the participant's attention was during one trial (attention.ts), from its presentation to the answer. */
export interface TrialAttention {
  /** Times the page left fullscreen. */
  fullscreenExits: number;
  /** Times the window lost focus (another window or tab came to the front). */
  blurs: number;
  /** Times the page became hidden (visibilitychange). */
  hiddenCount: number;
  /** Total time the window was without focus or hidden, in ms. */
  awayMs: number;
  /** Total time the study was paused for being out of fullscreen, in ms. */
  pausedMs: number;
}

/** How the trial was shown: the window in CSS px, the stage canvas in device px, fullscreen or not. */
export interface TrialDisplay {
  viewportWidth: number;
  viewportHeight: number;
  canvasWidthPx: number;
  canvasHeightPx: number;
  fullscreen: boolean;
  /** The figure's height on screen as drawn, in CSS px, when the protocol sets one (presentation.figureHeight). */
  figureHeightPx: number | null;
  /** CSS px per cm from the session's calibration, when the protocol's size needs one. */
  pxPerCm: number | null;
}

/** Per-trial presentation timing from requestAnimationFrame. */
export interface FrameTiming {
  refreshHz: number | null;
  frames: number;
  droppedFrames: number;
  longestFrameMs: number | null;
  presentationMs: number;
}

/** One flat row per trial: everything the analysis needs without joining tables. */
export interface TrialRecord {
  trialId: string;
  sessionKey: string;
  sequence: number;
  participant: string;
  protocolId: string;
  protocolHash: string;
  trial: string;
  block: TrialBlock;
  index: number;
  procedure: string;
  track: string | null;
  caseId: string | null;
  condition: string | null;
  method: string | null;
  run: string | null;
  clip: string;
  clipFile: string;
  codec: string;
  knob: string;
  knobValue: number;
  level: number;
  params: string;
  cr: number | null;
  referenceSide: string | null;
  response: string;
  correct: boolean | null;
  scoreA: number | null;
  scoreB: number | null;
  scoreReference: number | null;
  scoreTest: number | null;
  /** DSCQS difference score: reference − test. */
  difference: number | null;
  score: number | null;
  rtMs: number;
  /** Adaptive track state after this trial. */
  levelAfter: number | null;
  reversals: number | null;
  thresholdAfter: number | null;
  refreshHz: number | null;
  frames: number;
  droppedFrames: number;
  longestFrameMs: number | null;
  presentationMs: number;
  presentedAt: string;
  respondedAt: string;
  recruitment: string;
  /** The browser session that answered (upload-wire.ts `SessionHeader.sessionId`). */
  sessionId: string;
  /** SHA-256 (hex) of the primitive database the stimuli were encoded with, when the codec needs one. */
  databaseSha256: string | null;
  /** TrialDisplay and TrialAttention, flattened; null in records from before they were kept. */
  viewportWidth: number | null;
  viewportHeight: number | null;
  canvasWidthPx: number | null;
  canvasHeightPx: number | null;
  fullscreen: boolean | null;
  figureHeightPx: number | null;
  pxPerCm: number | null;
  fullscreenExits: number | null;
  blurs: number | null;
  hiddenCount: number | null;
  awayMs: number | null;
  pausedMs: number | null;
  /** The session's condition group and how it was assigned (`balanced`, `hash`, `random`); null without conditions. */
  assignedCondition: string | null;
  assignment: string | null;
  /** The part of a protocol with parts the trial belongs to, and its position in the session's order (0-based). */
  part: string | null;
  partIndex: number | null;
}
