# A minimal PNG reader (8/16-bit grey, RGB, RGBA; no interlace) for the development scripts here.
import zlib, struct
def read_png(path):
    data=open(path,'rb').read(); assert data[:8]==b'\x89PNG\r\n\x1a\n'
    pos=8; idat=b''
    while pos<len(data):
        n,=struct.unpack('>I',data[pos:pos+4]); t=data[pos+4:pos+8]; c=data[pos+8:pos+8+n]; pos+=12+n
        if t==b'IHDR': w,h,bd,ct=struct.unpack('>IIBB',c[:10])
        elif t==b'IDAT': idat+=c
    ch={0:1,2:3,4:2,6:4}[ct]; bpp=max(1,ch*bd//8); stride=w*ch*bd//8
    raw=zlib.decompress(idat); out=[]; prev=bytearray(stride); p=0
    for y in range(h):
        f=raw[p]; line=bytearray(raw[p+1:p+1+stride]); p+=1+stride
        for i in range(stride):
            a=line[i-bpp] if i>=bpp else 0; b=prev[i]; cc=prev[i-bpp] if i>=bpp else 0
            if f==1: line[i]=(line[i]+a)&255
            elif f==2: line[i]=(line[i]+b)&255
            elif f==3: line[i]=(line[i]+(a+b)//2)&255
            elif f==4:
                pa=abs(b-cc); pb=abs(a-cc); pc=abs(a+b-2*cc)
                pr=a if pa<=pb and pa<=pc else (b if pb<=pc else cc); line[i]=(line[i]+pr)&255
        out.append(bytes(line)); prev=line
    def px(x,y):
        row=out[y]
        if bd==16: return tuple(struct.unpack('>H',row[(x*ch+k)*2:(x*ch+k)*2+2])[0] for k in range(ch))
        return tuple(row[x*ch+k] for k in range(ch))
    return w,h,px
