// HTTP client of the hitch API (docs/api.md): builds URLs relative to the page (so the bundle
// works behind a reverse proxy under any path), adds the operator token kept in sessionStorage
// ("hitch.token"), and never throws: every call resolves to
//   {ok, status, data, error: {code, message, ...} | null, network: bool}.
// A network failure (Wi-Fi down, server stopped) is {ok: false, status: 0, network: true}.

const TOKEN_KEY = 'hitch.token';

/** The saved operator token, or "" (sessionStorage can be unavailable: private modes). */
export function getToken() {
  try {
    return sessionStorage.getItem(TOKEN_KEY) || '';
  } catch {
    return '';
  }
}

/** Saves the token for this browser session; an empty token forgets it. */
export function setToken(token) {
  try {
    if (token) sessionStorage.setItem(TOKEN_KEY, token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch {
    /* storage refused: the token lives only in this page */
  }
}

/** Absolute URL of an API path such as "api/v1/status" (no leading slash), with a query. */
export function apiUrl(path, query) {
  const url = new URL(path.replace(/^\//, ''), document.baseURI);
  if (query) {
    for (const [k, v] of Object.entries(query)) {
      if (v !== undefined && v !== null && v !== '') url.searchParams.set(k, String(v));
    }
  }
  return url;
}

/** The WebSocket URL of the live stream (token as access_token: browsers cannot set headers). */
export function streamUrl() {
  const url = apiUrl('api/v1/stream');
  url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
  const token = getToken();
  if (token) url.searchParams.set('access_token', token);
  return url.toString();
}

/**
 * One request. options: {method, query, body (string|object), contentType, accept, timeoutMs}.
 * Objects are sent as JSON. Resolves, never rejects.
 */
export async function request(path, options = {}) {
  const method = options.method || 'GET';
  const headers = {};
  const token = getToken();
  if (token) headers.Authorization = `Bearer ${token}`;
  let body = options.body;
  if (body !== undefined && typeof body !== 'string') {
    body = JSON.stringify(body);
    headers['Content-Type'] = 'application/json';
  } else if (body !== undefined) {
    headers['Content-Type'] = options.contentType || 'application/json';
  }
  if (options.accept) headers.Accept = options.accept;
  const controller = new AbortController();
  const timer = setTimeout(() => controller.abort(), options.timeoutMs || 10000);
  try {
    const response = await fetch(apiUrl(path, options.query), {
      method,
      headers,
      body,
      cache: 'no-store',
      signal: controller.signal,
    });
    const text = await response.text();
    let data = null;
    const type = response.headers.get('Content-Type') || '';
    if (type.includes('json') && text) {
      try {
        data = JSON.parse(text);
      } catch {
        data = null;
      }
    } else {
      data = text;
    }
    const error = response.ok
      ? null
      : (data && typeof data === 'object' && data.error) || {
          code: `http_${response.status}`,
          message: `HTTP ${response.status} ${response.statusText}`,
        };
    return { ok: response.ok, status: response.status, data, error, network: false };
  } catch (e) {
    const message = e && e.name === 'AbortError' ? 'no answer (timeout)' : 'no answer (network)';
    return { ok: false, status: 0, data: null, error: { code: 'network', message }, network: true };
  } finally {
    clearTimeout(timer);
  }
}

/**
 * A human-readable line for a failed answer: the refusal and message of a 409, the reason of
 * a 401/403, or the message of any other error.
 */
export function describeError(answer) {
  const e = answer.error || {};
  if (answer.network) return `No answer from the vehicle (${e.message || 'network'})`;
  if (answer.status === 401) {
    return `Unauthorized: ${e.message || 'a token is required'}. Enter the operator token.`;
  }
  if (answer.status === 403) return `Forbidden: ${e.message || 'not allowed'}`;
  if (answer.status === 409) {
    const faults = Array.isArray(e.faults) && e.faults.length ? ` (faults: ${e.faults.join(', ')})` : '';
    return `Refused: ${e.refusal || 'refused'} (${e.message || ''})${faults}`;
  }
  return `Error ${answer.status}: ${e.code ? `${e.code}: ` : ''}${e.message || ''}`;
}

// The routes the dashboard uses.
export const api = {
  status: () => request('api/v1/status'),
  setMode: (mode) => request('api/v1/mode', { method: 'POST', body: { mode } }),
  engage: () => request('api/v1/engage', { method: 'POST', body: {} }),
  disengage: () => request('api/v1/disengage', { method: 'POST', body: {} }),
  activeTrajectory: () => request('api/v1/trajectories/active'),
  trajectories: () => request('api/v1/trajectories'),
  uploadTrajectory: (text, contentType, name, dryRun) =>
    request('api/v1/trajectories', {
      method: 'POST',
      body: text,
      contentType,
      query: { name, dry_run: dryRun ? 'true' : 'false' },
      timeoutMs: 30000,
    }),
  activateTrajectory: (id, version) =>
    request(`api/v1/trajectories/${encodeURIComponent(id)}/activate`, {
      method: 'POST',
      query: { version },
    }),
  runs: (query) => request('api/v1/runs', { query }),
  run: (id) => request(`api/v1/runs/${encodeURIComponent(id)}`),
  runSummary: (id) => request(`api/v1/runs/${encodeURIComponent(id)}/summary`),
  runSamples: (id, query) =>
    request(`api/v1/runs/${encodeURIComponent(id)}/samples`, { query, timeoutMs: 30000 }),
  runCsvUrl: (id) => apiUrl(`api/v1/runs/${encodeURIComponent(id)}/samples`, { format: 'csv' }),
};
