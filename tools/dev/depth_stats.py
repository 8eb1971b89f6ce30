# Depth statistics of RGB-D frames (a directory with depth.png and camera.json each: the real
# frames, or `meshgrasp render` output) for matching the sensor model (issue 16): valid pixels,
# the 7 x 7 plane-fit residual by depth, holes near depth jumps.
# Usage: tools/dev/depth_stats.py FRAME_DIR...
import sys, json, math, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); import png_read as P
def load(depth_png, cam_json):
    cam=json.load(open(cam_json)); w,h,px=P.read_png(depth_png)
    s=cam.get('depth_scale',1.0)
    Z=[[px(u,v)[0]*s/1000.0 for u in range(w)] for v in range(h)]
    return Z,w,h
def grey_holes(d, Z, w, h):
    # Share of pixels without depth per grey level of the colour image (bins of 32 levels).
    _, _, cp = P.read_png(d + '/color.png'); bins = {}
    for v in range(2, h - 2, 2):
        for u in range(2, w - 2, 2):
            r, g, b = cp(u, v)[:3]; k = min(4, int((r + g + b) / 3 // 32))
            t = bins.setdefault(k, [0, 0]); t[0] += 1; t[1] += Z[v][u] <= 0
    return {k * 32: round(t[1] / t[0], 3) for k, t in sorted(bins.items())}
def stats(Z,w,h,holes_by_grey):
    valid=sum(1 for r in Z for z in r if z>0); tot=w*h
    # noise: 7x7 windows every 8 px, all valid, depth range < 2 cm; plane fit residual
    bins={}
    for v in range(4,h-4,8):
        for u in range(4,w-4,8):
            pts=[(du,dv,Z[v+dv][u+du]) for dv in range(-3,4) for du in range(-3,4)]
            if any(p[2]<=0 for p in pts): continue
            zs=[p[2] for p in pts]
            if max(zs)-min(zs)>0.03: continue
            # least squares z = a du + b dv + c (du,dv symmetric -> decoupled)
            n=len(pts); c=sum(zs)/n
            a=sum(p[0]*p[2] for p in pts)/sum(p[0]**2 for p in pts)
            b=sum(p[1]*p[2] for p in pts)/sum(p[1]**2 for p in pts)
            res=[p[2]-(a*p[0]+b*p[1]+c) for p in pts]
            sd=math.sqrt(sum(r*r for r in res)/(n-3))
            zb=0.2*math.floor(c/0.2)
            bins.setdefault(round(zb,1),[]).append(sd)
    noise={k:round(sorted(v)[len(v)//2]*1000,2) for k,v in sorted(bins.items()) if len(v)>=20}
    # edges: depth jumps > 3 cm between valid 4-neighbours; holes within 2 px of a jump
    near_jump=0; near_jump_holes=0; jumps=set()
    for v in range(1,h-1):
        for u in range(1,w-1):
            z=Z[v][u]
            if z<=0: continue
            for du,dv in ((1,0),(0,1)):
                z2=Z[v+dv][u+du]
                if z2>0 and abs(z-z2)>0.03: jumps.add((u,v))
    band=set()
    for (u,v) in jumps:
        for dv in range(-2,3):
            for du in range(-2,3):
                band.add((u+du,v+dv))
    holes_band=sum(1 for (u,v) in band if 0<=u<w and 0<=v<h and Z[v][u]<=0)
    # holes adjacent to valid pixels (hole border) per valid pixel: shadow bands and dropouts
    return {'holes_by_grey': holes_by_grey, 'valid':round(valid/tot,3),'noise_mm_by_z':noise,'jump_px':len(jumps),'holes_in_jump_band':round(holes_band/max(1,len(band)),3)}
for d in sys.argv[1:]:
    dpng = d+'/depth.png'; cj=d+'/camera.json'
    Z,w,h=load(dpng,cj); holes_by_grey=grey_holes(d,Z,w,h); print(d.rstrip('/').split('/')[-1], json.dumps(stats(Z,w,h,holes_by_grey)))
