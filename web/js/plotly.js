// plotly.js - loads Plotly.js (web/node_modules/plotly.js-cartesian-dist-min,
// served by qcard) the first time a view needs a plot. The page draws only
// cartesian traces (scatter, bar), so it takes Plotly's cartesian bundle: a
// third of the full one (1.5 MB against 4.8 MB), which is what the browser
// parses before the first plot.
const SRC = '/node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js';
let loading = null;

export function loadPlotly() {
  if (window.Plotly) return Promise.resolve(window.Plotly);
  if (!loading) {
    loading = new Promise((resolve, reject) => {
      const s = document.createElement('script');
      s.src = SRC;
      s.async = true;
      s.onload = () => (window.Plotly ? resolve(window.Plotly) : reject(new Error(`${SRC} did not define Plotly`)));
      s.onerror = () => {
        loading = null;
        s.remove();
        reject(new Error(`cannot load ${SRC}: run npm ci in web/ (scripts/build.sh does it)`));
      };
      document.head.append(s);
    });
  }
  return loading;
}
