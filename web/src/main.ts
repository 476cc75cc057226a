/** Entry point of the web app. */
import { startFirstPage } from './playground/first-page.ts';

startFirstPage(document);
