/** Entry point of the web app: each page is its own chunk, so a study never downloads the playground. */
const route = new URLSearchParams(window.location.search);
if (route.has('study')) {
  // Participant view of a protocol (study-protocols/); builds its own DOM.
  void import('./study/study-app.ts').then(({ startStudy, studyOptions }) => startStudy(document, studyOptions(route)));
} else if (route.has('results')) {
  void import('./analysis/results-page.ts').then(({ startResultsPage }) => startResultsPage(document));
} else {
  void import('./playground/playground-page.ts').then(({ startPlayground }) => startPlayground(document));
}
