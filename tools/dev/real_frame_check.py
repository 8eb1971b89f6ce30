# The by-eye check of issue 16: detect with a classifier on the eight real frames of
# ../shared/data/real-rgbd, and what each labelled point's segment was named. 26 points, one on
# each object, picked by eye: 18 objects of the five classes (want the class) and 8 others (want
# none of the five; a hesitant "?" or a pose-check rejection counts as none).
# Usage: tools/dev/real_frame_check.py CLASSIFIER.yml [detect flags...]
#   (MESHGRASP: the binary, default build/bin/meshgrasp; REAL_RGBD: the frames' directory)
import json, os, subprocess, sys, tempfile
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); import png_read as P
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
B = os.environ.get('MESHGRASP', os.path.join(ROOT, 'build/bin/meshgrasp'))
R = os.environ.get('REAL_RGBD', os.path.join(ROOT, '..', 'shared', 'data', 'real-rgbd'))
TMP = tempfile.mkdtemp()
pts={
 'posecnn_ycbv_demo_000001':[('drill',150,300,None),('banana',190,420,None),('cracker box',420,180,'box'),('mustard',360,380,'bottle'),('soup can',430,320,'can')],
 'posecnn_ycbv_demo_000002':[('bleach',260,200,'bottle'),('master chef can',355,260,'can'),('soup can lying',440,310,'can'),('sugar box',265,380,'box'),('scissors',120,360,None),('white mug',540,70,'cup'),('ball',525,205,None)],
 'posecnn_ycbv_demo_000003':[('potted meat',220,255,'can'),('soup can',225,400,'can'),('red bowl',380,300,None)],
 'posecnn_ycbv_demo_000004':[('pitcher',300,250,'teapot'),('tuna',270,390,'can'),('mustard',390,380,'bottle')],
 'posecnn_ycbv_demo_000005':[('cracker box',245,95,'box'),('bleach',170,220,'bottle'),('drill',330,200,None),('sugar box',270,380,'box'),('clamp',430,330,None)],
 '6dofgn_cheezit':[('cheezit',430,200,'box')],
 '6dofgn_blue_mug':[('blue mug',330,260,'cup')],
 '6dofgn_white_bowl':[('white bowl',370,300,None)],
}
clf=sys.argv[1]; extra=sys.argv[2:]
right=wrong_named=seg_missing=0; tot_obj=tot_none=none_ok=0; lines=[]
for f,items in pts.items():
    subprocess.run([B,'detect','--color',f'{R}/{f}/color.png','--depth',f'{R}/{f}/depth.png','--camera',f'{R}/{f}/camera.json','--classifier',clf,'--json',TMP+'/rp.json','--segments',TMP+'/rp.png']+extra,stdout=subprocess.DEVNULL,stderr=subprocess.DEVNULL,check=True)
    d=json.load(open(TMP+'/rp.json')); w,h,px=P.read_png(TMP+'/rp.png')
    for name,u,v,want in items:
        lab=px(u,v)[0]
        got='no segment'
        if lab:
            got='background'
            for s in d['detections']:
                if s['segment']['index']==lab-1:
                    got=s['class'] if s['status']=='ok' else s['class']+'?'
                    if s['rejected_class_id']: got='rej'+str(s['rejected_class_id'])
        if want is None:
            tot_none+=1; ok = got.rstrip('?') not in ('cup','can','teapot','box','bottle') or got.endswith('?')
            none_ok+=ok
        else:
            tot_obj+=1; ok = got==want; right+=ok
        lines.append(f"  {f[-6:]} {name:16s} want {str(want):7s} got {got:12s} {'ok' if ok else 'X'}")
print('\n'.join(lines))
print(f"named right {right}/{tot_obj}; non-objects not named {none_ok}/{tot_none}")
