/**
 * CPU time by process role, read from /proc (Linux), for the browser benches (bench_drag.mjs,
 * bench_drawcalls.mjs).
 */
import { readdirSync, readFileSync } from 'node:fs';

/**
 * CPU seconds so far of this script's process tree, by role: the server(s), Chromium's GPU process
 * (SwiftShader rasterises there), its renderer (the page), the rest of Chromium, and this client.
 * Read from /proc (Linux); an empty map elsewhere.
 */
export function cpuByRole(serverPids) {
  const HZ = 100; // USER_HZ: the unit of utime / stime in /proc/<pid>/stat on Linux
  const procs = new Map();
  let entries;
  try {
    entries = readdirSync('/proc').filter((d) => /^\d+$/.test(d));
  } catch {
    return new Map();
  }
  for (const pid of entries) {
    try {
      const stat = readFileSync(`/proc/${pid}/stat`, 'utf8');
      const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' '); // after "pid (comm) "
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8').replaceAll('\0', ' ');
      procs.set(Number(pid), { ppid: Number(fields[1]), ticks: Number(fields[11]) + Number(fields[12]), cmd });
    } catch {
      // exited while we looked
    }
  }
  const ancestorIs = (pid, root) => {
    for (let p = pid, hops = 0; p > 1 && hops < 64; p = procs.get(p)?.ppid ?? 0, hops++) if (p === root) return true;
    return false;
  };
  const roles = new Map();
  // the whole machine (/proc/stat's first line, summed over cores): 'steal' is time the hypervisor
  // gave this VM's cores to someone else, which slows every process here alike
  try {
    const [, user, nice, system, idle, iowait, irq, softirq, steal] = readFileSync('/proc/stat', 'utf8').split('\n')[0].trim().split(/\s+/).map(Number);
    roles.set('machine: idle', (idle + iowait) / HZ);
    roles.set('machine: stolen by the hypervisor', steal / HZ);
    roles.set('machine: busy', (user + nice + system + irq + softirq) / HZ);
  } catch {
    // not Linux
  }
  for (const [pid, { ticks, cmd }] of procs) {
    let role = null;
    if (serverPids.some((server) => ancestorIs(pid, server))) role = 'server';
    else if (pid === process.pid) role = 'bench client (node)';
    else if (ancestorIs(pid, process.pid)) {
      if (cmd.includes('--type=gpu-process')) role = 'Chromium GPU process';
      else if (cmd.includes('--type=renderer')) role = 'Chromium renderer';
      else role = 'Chromium, other';
    }
    if (role) roles.set(role, (roles.get(role) ?? 0) + ticks / HZ);
  }
  return roles;
}

/** Per-role share of one core between two cpuByRole snapshots `seconds` apart. */
export function cpuShares(before, after, seconds) {
  return [...after.entries()].map(([role, s]) => ({ role, share: (s - (before.get(role) ?? 0)) / seconds }));
}
