#!/usr/bin/env python3
# usage: scripts/shard_balance.py REPORT.json [EARLIER.json]
# Per-shard cost of a report's cases under the old (FNV-1a of the case id mod N)
# and the new (Weyl sequence over the task position) assignment.
# cost of a case = sum over its timing entries of cpu median x repetitions.
import json, sys
from collections import defaultdict
def fnv(s):
    h=1469598103934665603  # featbench's basis (harness/core/util.cpp)
    for b in s.encode(): h^=b; h=(h*0x100000001b3)%2**64
    return h
G=0x9E3779B97F4A7C15
r=json.load(open(sys.argv[1]))
whole={"classification3d","places","recognition3d"}
pos=defaultdict(int); cases=[]
for rec in r['records']:
    k=pos[rec['label']]; pos[rec['label']]+=1
    if rec['task'] in whole: continue
    c=0.0
    for t in rec.get('timing',{}).values():
        if isinstance(t,dict) and 'cpu_ms' in t and isinstance(t['cpu_ms'],dict):
            c+=t['cpu_ms']['median']*t.get('repetitions',1)
    cases.append((rec['label'],k,rec['case_id'],c))
tot=sum(c for *_,c in cases)
print(f"{len(cases)} cases, {tot/1e3:.1f} CPU-s of timed calls (tasks that run whole left out)")
for n in [2,4,8,16]:
    for name,f in [("hash", lambda l,k,i: fnv(i)%n), ("weyl", lambda l,k,i: (((fnv(l)+k*G)%2**64)*n)>>64)]:
        s=[0.0]*n; cnt=[0]*n
        for l,k,i,c in cases: j=f(l,k,i); s[j]+=c; cnt[j]+=1
        print(f"N={n:2d} {name}: max/mean cost {max(s)/(tot/n):.3f}, min/mean {min(s)/(tot/n):.3f}, counts {min(cnt)}..{max(cnt)}")
# With EARLIER: longest-first dealt by its costs (as --shard-costs), loads measured on REPORT
if len(sys.argv) > 2:
    prev=json.load(open(sys.argv[2])); pos=defaultdict(int); pc={}
    for rec in prev['records']:
        k=pos[rec['label']]; pos[rec['label']]+=1
        if rec['task'] in whole: continue
        c=0.0
        for t in rec.get('timing',{}).values():
            if isinstance(t,dict) and isinstance(t.get('cpu_ms'),dict): c+=t['cpu_ms']['median']*t.get('repetitions',1)
        pc[(rec['label'],k)]=c
    order=sorted(pc, key=lambda lk:(-pc[lk], lk))
    for n in [2,4,8,16]:
        load=[0.0]*n; dealt={}
        for lk in order:
            j=min(range(n), key=lambda i:(load[i],i)); load[j]+=pc[lk]; dealt[lk]=j
        s=[0.0]*n
        for l,k,i,c in cases: s[dealt[(l,k)]]+=c
        print(f"N={n:2d} lpt (costs of {sys.argv[2]}): max/mean cost {max(s)/(tot/n):.3f}, min/mean {min(s)/(tot/n):.3f}")
