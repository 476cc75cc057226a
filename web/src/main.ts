/** Entry point of the web app: each page is its own chunk, so a study never downloads the playground. */
const route = new URLSearchParams(window.location.search);
if ('jatos' in window) {
  // A JATOS component page (package:jatos puts jatos.js before this script): JATOS names the
  // protocol and the participant, receives the results and ends the study.
  void Promise.all([import('./study/study-app.ts'), import('./study/jatos.ts')]).then(async ([{ startStudy, studyOptions }, { jatosHost, jatosSession }]) => {
    const start = await jatosSession().catch((error: unknown) => {
      document.body.textContent = `This study cannot start: ${error instanceof Error ? error.message : String(error)}`;
      return null;
    });
    if (start !== null) await startStudy(document, { ...studyOptions(start.params), host: jatosHost(start) });
  });
} else if (route.has('study')) {
  // Participant view of a protocol (study-protocols/); builds its own DOM.
  void import('./study/study-app.ts').then(({ startStudy, studyOptions }) => startStudy(document, studyOptions(route)));
} else if (route.has('results')) {
  void import('./analysis/results-page.ts').then(({ startResultsPage }) => startResultsPage(document));
} else {
  void import('./playground/playground-page.ts').then(({ startPlayground }) => startPlayground(document));
}
