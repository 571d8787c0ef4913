// plotly.js - loads Plotly.js (web/node_modules/plotly.js-dist-min, served by
// qcard) the first time a view needs a plot: it is a 4.8 MB script whose start
// costs a second or more, which the job list does not need to pay.
const SRC = '/node_modules/plotly.js-dist-min/plotly.min.js';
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
