#!/usr/bin/env python3
"""Lengths of Rust functions (the fn line to its closing brace), by brace matching with strings,
chars and comments skipped. Usage: fnlen.py [--over N] DIR..."""
import re, sys, os
def strip(src):
    out=[];i=0;n=len(src)
    while i<n:
        c=src[i]
        if src.startswith('//',i):
            j=src.find('\n',i); j=n if j<0 else j; out.append(' '*(j-i)); i=j; continue
        if src.startswith('/*',i):
            j=src.find('*/',i)+2; out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j; continue
        m=re.match(r'r(#*)"',src[i:i+10]) if c=='r' and (i==0 or not (src[i-1].isalnum() or src[i-1]=='_')) else None
        if m:
            end='"'+m.group(1); j=src.find(end,i+len(m.group(0)))+len(end); out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j; continue
        if c=='"':
            j=i+1
            while src[j]!='"':
                j+= 2 if src[j]=='\\' else 1
            out.append(re.sub(r'[^\n]',' ',src[i:j+1])); i=j+1; continue
        if c=="'":
            m=re.match(r"'(\\.[^']*|[^\\'])'",src[i:i+12])
            if m: out.append(' '*len(m.group(0))); i+=len(m.group(0)); continue
        out.append(c); i+=1
    return ''.join(out)
over=0; args=sys.argv[1:]
if args and args[0]=='--over': over=int(args[1]); args=args[2:]
rows=[]
for d in args:
    for r,_,fs in os.walk(d):
        for f in fs:
            if not f.endswith('.rs'): continue
            p=os.path.join(r,f); s=strip(open(p).read())
            for m in re.finditer(r'\bfn\s+(\w+)',s):
                k=s.find('{',m.end()); semi=s.find(';',m.end())
                if k<0 or (0<=semi<k): continue
                depth=0;j=k
                while True:
                    if s[j]=='{': depth+=1
                    elif s[j]=='}':
                        depth-=1
                        if depth==0: break
                    j+=1
                a=s.count('\n',0,m.start())+1; b=s.count('\n',0,j)+1
                rows.append((b-a+1,p,a,m.group(1)))
rows.sort(reverse=True)
for n,p,a,name in rows:
    if n>over: print(f"{n:5} {p}:{a} {name}")
