// Colours and line widths of the sunlight theme, shared by the map, the plots and the legends
// (dark, saturated colours on white; each pair told apart by hue AND by dash or shape).

export const COLORS = {
  path: '#1d1d1d',
  tractor: '#0038a8', // dark blue
  trailer: '#c43c00', // dark orange
  truth: '#000000',
  mu: '#006b2e', // dark green
  kappa: '#6a1b9a', // purple
  eta: '#8a5a00', // brown
  period: '#c8001e', // red
  curveTractor: 'rgba(0, 56, 168, 0.13)',
  curveTrailer: 'rgba(196, 60, 0, 0.85)',
  runs: ['#0038a8', '#c43c00', '#006b2e'],
};

// Agent slots of the timing plot: [preparation, feedback] per slot.
export const AGENT_COLORS = [
  ['#0038a8', '#4f86f7'],
  ['#c43c00', '#f08a4b'],
];
