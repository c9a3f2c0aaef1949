// A small static file server for the viewer: serves dist/ at / and a run folder at /run/.
//
//   node serve.mjs [RUN_DIR] [--port N]      then open http://127.0.0.1:N/
//
// `startServer({ root, mounts, port })` is used by the tests (port 0: a free port).

import { createServer } from 'node:http';
import { createReadStream, statSync } from 'node:fs';
import { resolve, join, extname, sep, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json; charset=utf-8', '.svg': 'image/svg+xml',
  '.png': 'image/png', '.ply': 'application/octet-stream', '.vgrd': 'application/octet-stream',
  '.vtre': 'application/octet-stream',
};

/**
 * @param {{root: string, mounts?: Record<string, string>, port?: number, host?: string}} opts
 *   mounts maps a URL prefix such as '/run/' to a folder.
 * @returns {Promise<{server: import('node:http').Server, url: string, close: () => Promise<void>}>}
 */
export function startServer({ root, mounts = {}, port = 0, host = '127.0.0.1' }) {
  const table = [...Object.entries(mounts).map(([p, d]) => [p, resolve(d)]), ['/', resolve(root)]];
  const server = createServer((req, res) => {
    let path;
    try { path = decodeURIComponent(new URL(req.url, 'http://x').pathname); } catch { res.writeHead(400); res.end(); return; }
    const [prefix, dir] = table.find(([p]) => path.startsWith(p));
    let file = resolve(join(dir, path.slice(prefix.length)));
    if (file !== dir && !file.startsWith(dir + sep)) { res.writeHead(403); res.end('forbidden'); return; }
    let st;
    try {
      st = statSync(file);
      if (st.isDirectory()) { file = join(file, 'index.html'); st = statSync(file); }
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain' });
      res.end('not found');
      return;
    }
    res.writeHead(200, { 'content-type': TYPES[extname(file)] || 'application/octet-stream',
      'content-length': st.size, 'cache-control': 'no-cache' });
    if (req.method === 'HEAD') { res.end(); return; }
    createReadStream(file).pipe(res);
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => {
      const url = `http://${host}:${server.address().port}/`;
      ok({ server, url, close: () => new Promise((r) => { server.closeAllConnections?.(); server.close(() => r()); }) });
    });
  });
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  const here = dirname(fileURLToPath(import.meta.url));
  const args = process.argv.slice(2);
  const pi = args.indexOf('--port');
  const port = pi >= 0 ? Number(args.splice(pi, 2)[1]) : 8080;
  const runDir = args[0];
  const mounts = runDir ? { '/run/': runDir } : {};
  const { url } = await startServer({ root: join(here, 'dist'), mounts, port });
  console.log(`serving ${join(here, 'dist')}${runDir ? ` and ${resolve(runDir)} at /run/` : ''} on ${url}`);
}
