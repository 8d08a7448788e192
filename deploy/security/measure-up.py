#!/usr/bin/env python3
"""Security off vs on, side by side: time from `pkm launch sim --demo` to its "stack up" line
and the demo report's loop latency. Figures for the notes, not a test.
usage: measure-up.py PKM PKI_DIR off|on lockstep|rt RUNS [DOMAIN]"""
import json, subprocess, sys, tempfile, time

pkm, pki, mode, kind, runs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
domain = sys.argv[6] if len(sys.argv) > 6 else '0'
for i in range(runs):
    out = tempfile.mkdtemp(prefix='pkm-measure-up-')
    cmd = [pkm, 'launch', 'sim', '--demo', '--demo-duration', '10', '--out', out,
           '--domain', domain, '--rt-priority', '0']
    if kind == 'lockstep':
        cmd.append('--lockstep')
    if mode == 'on':
        cmd += ['--security', pki]
    t0 = time.monotonic()
    up = None
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in p.stdout:
        if up is None and '[launch] stack up' in line:
            up = time.monotonic() - t0
    p.wait()
    r = json.load(open(out + '/report.json'))
    lat = r.get('latency') or {}
    print('%s %s run %d: stack up %s, passed %s, rms %s m, loop latency p50 %s p99 %s p99.9 %s '
          'max %s us, late %s of %s cycles; failures %s' % (
              mode, kind, i, '%.2f s' % up if up else 'never', r['passed'],
              r.get('tracking', {}).get('rms_error_m'), lat.get('p50_us'), lat.get('p99_us'),
              lat.get('p999_us'), lat.get('max_us'), lat.get('late_cycles'), lat.get('cycles'),
              r.get('failures')), flush=True)
