(function(){
  // The episode replay: ships moved along the trajectories stored in the result files (the page's JSON data block),
  // linearly between samples; north up (screen x = east = y_m, screen y = -north = -x_m), hulls to scale.
  var data=document.getElementById('replay-data');
  var svg=document.getElementById('replay-view');
  if(!data||!svg){return;}
  var NS=svg.namespaceURI;  // the SVG namespace, without writing a URL into the page
  var all=JSON.parse(data.textContent);
  var select=document.getElementById('replay-episode');
  var play=document.getElementById('replay-play');
  var slider=document.getElementById('replay-time');
  var clock=document.getElementById('replay-clock');
  var note=document.getElementById('replay-note');
  var DURATION_MS=15000, TICK_MS=40;
  var episode=null, ships=[], tEnd=1, timer=null, timed=true;

  function el(name,attrs,parent){
    var e=document.createElementNS(NS,name);
    for(var k in attrs){e.setAttribute(k,attrs[k]);}
    (parent||svg).appendChild(e);
    return e;
  }
  function scr(p){return (p[1]).toFixed(1)+','+(-p[0]).toFixed(1);}
  function times(s){
    if(s.t){return s.t;}
    // results written before time stamps were kept: samples taken as evenly spaced over the replay
    var n=s.xy.length, out=[];
    for(var i=0;i<n;i++){out.push(n>1?i/(n-1):0);}
    return out;
  }
  function state(s,t){
    // position and heading of a ship at time t: interpolated; held at its last sample once it has ended
    var ts=s.times, xy=s.xy, n=xy.length;
    if(n===1||t<=ts[0]){return {p:xy[0],psi:n>1?course(xy[0],xy[1],s.psi):s.psi,k:0,done:false};}
    if(t>=ts[n-1]){return {p:xy[n-1],psi:s.psi,k:n-1,done:true};}
    var k=0;
    while(k<n-2&&ts[k+1]<=t){k++;}
    var f=(t-ts[k])/Math.max(ts[k+1]-ts[k],1e-9);
    var p=[xy[k][0]+f*(xy[k+1][0]-xy[k][0]),xy[k][1]+f*(xy[k+1][1]-xy[k][1])];
    return {p:p,psi:course(xy[k],xy[k+1],s.psi),k:k,done:false};
  }
  function course(a,b,fallback){
    var dx=b[0]-a[0], dy=b[1]-a[1];
    return (dx*dx+dy*dy)>1e-6?Math.atan2(dy,dx):fallback;
  }
  function hull(s,st){
    // a pointed hull of length L and beam B, bow forward; forward = (cos psi, sin psi), starboard = (-sin, cos)
    var L=s.L, B=s.B, c=Math.cos(st.psi), n=Math.sin(st.psi), out=[];
    var shape=[[L/2,0],[L/4,B/2],[-L/2,B/2],[-L/2,-B/2],[L/4,-B/2]];
    for(var i=0;i<shape.length;i++){
      var f=shape[i][0], r=shape[i][1];
      out.push(scr([st.p[0]+f*c-r*n, st.p[1]+f*n+r*c]));
    }
    return out.join(' ');
  }
  function load(index){
    stop();
    episode=all.episodes[index];
    while(svg.firstChild){svg.removeChild(svg.firstChild);}
    var vb=episode.viewBox, px=vb[2]/560, col=all.colours;
    svg.setAttribute('viewBox',vb.join(' '));
    el('rect',{x:vb[0],y:vb[1],width:vb[2],height:vb[3],fill:'#eef5fb'});
    episode.polygons.forEach(function(poly){el('polygon',{points:poly.map(scr).join(' '),fill:col.land});});
    episode.circles.forEach(function(c){el('circle',{cx:c[1],cy:-c[0],r:c[2],fill:col.obstacle});});
    episode.routes.forEach(function(r){
      el('polyline',{points:r.map(scr).join(' '),fill:'none',stroke:col.route,'stroke-opacity':'.45',
                     'stroke-width':px,'stroke-dasharray':(4*px)+' '+(3*px)});
    });
    timed=true; tEnd=0; ships=[];
    episode.ships.forEach(function(s){
      if(!s.t){timed=false;}
      var ship={name:s.name,L:s.L,B:s.B,r:s.r,psi:s.psi,xy:s.xy,times:times(s)};
      tEnd=Math.max(tEnd,ship.times[ship.times.length-1]);
      ship.trail=el('polyline',{fill:'none',stroke:s.colour,'stroke-width':1.6*px,'class':'trail'});
      ship.body=s.r!==null?el('circle',{r:s.r,fill:s.colour,'fill-opacity':'.5','class':'ship'})
                          :el('polygon',{fill:s.colour,'fill-opacity':'.85',stroke:col.ink,'stroke-width':.6*px,
                                         'class':'ship'});
      ship.dot=el('circle',{r:2.5*px,fill:s.colour,'class':'ship-dot'});
      var title=document.createElementNS(NS,'title');
      title.textContent=s.name+' ('+s.control+(s.end?', '+s.end:'')+')';
      ship.body.appendChild(title);
      ships.push(ship);
    });
    tEnd=Math.max(tEnd,1e-9);
    var x=vb[0]+8*px, y=vb[1]+vb[3]-8*px, tick=4*px, len=episode.scale_m;
    el('path',{d:'M'+x+','+(y-tick)+'V'+y+'H'+(x+len)+'V'+(y-tick),fill:'none',stroke:col.ink,
               'stroke-width':1.5*px,'class':'scale'});
    el('text',{x:x+len/2,y:y-3*px,'font-size':11*px,'text-anchor':'middle',fill:col.ink}).textContent=
      episode.scale_label;
    note.textContent=timed?'':'This result keeps no time stamps: samples are spread evenly over the replay.';
    slider.value=0;
    draw();
  }
  function draw(){
    var t=tEnd*slider.value/1000;
    ships.forEach(function(s){
      var st=state(s,t);
      var pts=s.xy.slice(0,st.k+1).map(scr);
      pts.push(scr(st.p));
      s.trail.setAttribute('points',pts.join(' '));
      if(s.r!==null){s.body.setAttribute('cx',st.p[1].toFixed(1));s.body.setAttribute('cy',(-st.p[0]).toFixed(1));}
      else{s.body.setAttribute('points',hull(s,st));}
      s.dot.setAttribute('cx',st.p[1].toFixed(1));
      s.dot.setAttribute('cy',(-st.p[0]).toFixed(1));
      s.body.setAttribute('opacity',st.done?'.45':'1');
    });
    clock.textContent=timed?(t.toFixed(0)+' s'):(Math.round(100*t)+' %');
  }
  function stop(){
    if(timer!==null){clearInterval(timer);timer=null;}
    play.textContent='Play';
  }
  function start(){
    if(+slider.value>=1000){slider.value=0;}
    play.textContent='Pause';
    timer=setInterval(function(){
      var v=Math.min(1000,+slider.value+1000*TICK_MS/DURATION_MS);
      slider.value=v;
      draw();
      if(v>=1000){stop();}
    },TICK_MS);
  }
  play.addEventListener('click',function(){if(timer===null){start();}else{stop();}});
  slider.addEventListener('input',function(){draw();});
  select.addEventListener('change',function(){load(+select.value);});
  Array.prototype.forEach.call(document.querySelectorAll('figure[data-replay]'),function(fig){
    fig.addEventListener('click',function(){
      select.value=fig.getAttribute('data-replay');
      load(+select.value);
      svg.scrollIntoView({block:'center'});
    });
  });
  load(0);
})();
