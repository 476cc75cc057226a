/**
 * bench-results/latest.html: one self-contained page (uPlot, its CSS, the plotting script and
 * the report inlined) that draws the R–D curves and speed bars; opens from disk, no server.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';

export function writePlotPage(report, repoRoot) {
  const uplot = path.join(repoRoot, 'node_modules', 'uplot', 'dist');
  const read = (file) => readFileSync(file, 'utf8');
  const json = JSON.stringify(report).replaceAll('<', '\\u003c');
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8"><link rel="icon" href="data:,">
<title>Codec benchmark ${report.date}</title>
<style>${read(path.join(uplot, 'uPlot.min.css'))}
body { font: 14px system-ui, sans-serif; margin: 1.5rem; } figure { margin: 1rem 0 2rem; }</style>
</head><body>
<h1>Codec benchmark</h1>
<p>Commit <code>${report.commit}</code> · ${report.machine.cpu}, ${report.machine.cores} cores · ${report.date}. Numbers and method: <code>latest.md</code>.</p>
<div id="plots"></div>
<script>${read(path.join(uplot, 'uPlot.iife.min.js'))}</script>
<script>window.BENCH = ${json};</script>
<script>${read(path.join(path.dirname(new URL(import.meta.url).pathname), 'plot', 'results-plot.js'))}</script>
</body></html>
`;
}
