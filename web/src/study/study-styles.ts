/** The participant view's own styles, so it does not depend on the playground's page. */
export const STUDY_CSS = `
.study { font: 16px/1.5 system-ui, sans-serif; color: #e8eaf0; background: #16181d; min-height: 100vh; margin: 0; padding: 16px 24px; box-sizing: border-box; }
.study h1 { font-size: 1.3rem; margin: 0 0 8px; }
.study .card { max-width: 720px; margin: 8vh auto; }
.study button { font: inherit; padding: 8px 18px; margin: 4px; border-radius: 6px; border: 1px solid #5b6270; background: #2b303b; color: inherit; cursor: pointer; }
.study button:disabled { opacity: 0.4; cursor: default; }
.study button.selected { background: #5b8def; border-color: #5b8def; }
.study button.highlighted { outline: 2px solid #e8eaf0; outline-offset: 2px; }
.study .scale-row.active > strong { text-decoration: underline; }
.study .warning { color: #ffd27a; }
.study .checks { list-style: none; padding: 0; }
.study .calibration-card { margin: 16px auto; background: #9aa1ad; border-radius: 3.5% / 5.5%; }
.study input[type=range] { width: min(600px, 90%); }
.study .progress { height: 6px; background: #2b2f38; border-radius: 3px; overflow: hidden; margin: 4px 0 12px; }
.study .progress > div { height: 100%; background: #5b8def; }
.study .stage { position: relative; height: 62vh; min-height: 320px; }
.study .stage canvas { width: 100%; height: 100%; display: block; }
.study .grey-card { position: absolute; inset: 0; background: #808080; }
.study .stage-label { position: absolute; top: 8px; left: 50%; transform: translateX(-50%); font-size: 2rem; font-weight: 600; }
.study .controls { text-align: center; margin-top: 12px; }
.study .scale-row { display: flex; justify-content: center; align-items: center; gap: 4px; flex-wrap: wrap; }
.study .error { color: #ff8b8b; white-space: pre-wrap; }
.study .muted { color: #9aa1ad; }
`;
