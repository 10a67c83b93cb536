function test_openofm_mex(default_dir, ref_dir, tmp_dir)
%TEST_OPENOFM_MEX  The +openofm package through the MEX gateway, against the
%   C library's own numbers (mex_reference, exact doubles) on openOFM's Default
%   subject, plus the error identifiers. Run by run_octave_tests.sh; any
%   failed check is an error (octave-cli exits non-zero).
  st = fullfile(default_dir, 'static.c3d');
  dy = fullfile(default_dir, 'dynamic.c3d');
  tol = 1e-12;   % the gateway copies the library's doubles: 0 is expected

  % --- read_c3d: the header numbers of the file (shared/docs/MODEL_NOTES.md)
  c = openofm.read_c3d(dy);
  check(size(c.points, 1) == 205 && c.first_frame == 191 && c.rate == 100, ...
        'read_c3d: 205 frames from 191 at 100 Hz');
  k = find(strcmp(c.labels, 'RHEE'));
  check(numel(k) == 1 && isequaln(c.markers.RHEE, c.points(:, :, k)), 'read_c3d: markers.RHEE');
  check(ischar(c.parameters.POINT.UNITS), 'read_c3d: POINT.UNITS is text');

  % --- process, v1.0 and v1.1, against the library
  out10 = openofm.process(st, dy);
  d10 = compare(out10, fullfile(ref_dir, 'v10'), tol, 'process v1.0');
  out11 = openofm.process(st, dy, 'Model', '1.1');
  d11 = compare(out11, fullfile(ref_dir, 'v11'), tol, 'process v1.1');
  check(~isequaln(out10.RHFTBA, out11.RHFTBA), 'v1.1 differs from v1.0');

  % --- options mirror the CLI flags (the reference was given the settings)
  outo = openofm.process(st, dy, 'HindFootFlat', 'R', 'MarkerDiameter', 14, ...
                         'NoReplace4', true, 'Set', {'RKneeWidth', 100});
  dop = compare(outo, fullfile(ref_dir, 'options'), tol, 'process with options');
  check(~isequaln(outo.RHFTBA, out10.RHFTBA), 'the options change the outputs');

  % --- static + dynamic, calibration as struct and as file
  cal = openofm.static(st);
  check(strcmp(cal.version, '1.0') && all(cal.side_present), 'static: v1.0, both feet');
  % the side values as the CLI spells them: 'left'/'right' are 'L'/'R', any case
  cal_l = openofm.static(st, 'HindFootFlat', 'left');
  cal_L = openofm.static(st, 'HindFootFlat', 'L');
  check(strcmp(cal_l.text, cal_L.text), "HindFootFlat 'left' == 'L'");
  check(~strcmp(cal_l.text, cal.text), "HindFootFlat 'left' changes the calibration");
  cal_right = openofm.static(st, 'UseFloorFF', 'RIGHT');
  cal_r = openofm.static(st, 'UseFloorFF', 'r');
  check(strcmp(cal_right.text, cal_r.text), "UseFloorFF 'RIGHT' == 'r'");
  check(~strcmp(cal_r.text, cal.text), "UseFloorFF 'r' changes the calibration");
  check(same(openofm.process(st, dy, 'HindFootFlat', 'Right', 'MarkerDiameter', 14, ...
                             'NoReplace4', true, 'Set', {'RKneeWidth', 100}), outo), ...
        "process: HindFootFlat 'Right' == 'R'");
  [outd, info] = openofm.dynamic(dy, cal);
  check(info.first_frame == 191 && info.rate == 100 && info.nframes == 205, 'dynamic info');
  check(same(outd, out10), 'dynamic(static()) == process');
  f = fullfile(tmp_dir, 'subject.calib');
  fid = fopen(f, 'w'); fwrite(fid, cal.text); fclose(fid);
  check(same(openofm.dynamic(dy, f), out10), 'dynamic with a calibration file == process');

  % --- Plug-in Gait: 'PiG', 'on' (14 mm markers, as Vicon ran it) gives
  % Vicon's own PiG angles (dynamic_processed.c3d) to 1e-4 deg, validity
  % exact; 'PiG', 'off' none, for the walking trial too
  pg = openofm.process(st, dy, 'PiG', 'on', 'PiGMarkerDiameter', 14);
  vp = openofm.read_c3d(fullfile(default_dir, 'dynamic_processed.c3d'));
  pworst = 0;
  pig = {'PelvisAngles', 'HipAngles', 'KneeAngles', 'AnkleAngles', 'FootProgressAngles'};
  for s = 'LR'
    for a = 1:numel(pig)
      n = [s pig{a}];
      check(isfield(pg, n) && isfield(vp.markers, n), ['process PiG on: ' n]);
      ref = vp.markers.(n);
      ours = pg.(n);
      check(isequal(isnan(ref), isnan(ours)), ['PiG validity as Vicon: ' n]);
      ok = ~isnan(ref);
      pworst = max(pworst, max(abs(ours(ok) - ref(ok))));
    end
  end
  check(pworst < 1e-4, sprintf('PiG angles vs Vicon: %g deg', pworst));
  po = openofm.process(st, dy, 'PiG', 'off');
  check(~isfield(po, 'LKneeAngles') && isfield(po, 'LHFTBA'), 'process PiG off: no PiG channels');
  printf('octave mex: Plug-in Gait angles vs Vicon max %g deg\n', pworst);
  % calib [] with 'PiG', 'only': Plug-in Gait from the trial's own values
  % (as `ofm dynamic TRIAL --pig only`; a calibration was required before),
  % Vicon's angles again; [] without it is refused
  pa = openofm.dynamic(dy, [], 'PiG', 'only', 'PiGMarkerDiameter', 14);
  aworst = 0;
  for s = 'LR'
    for a = 1:numel(pig)
      n = [s pig{a}];
      ref = vp.markers.(n);
      check(isfield(pa, n) && isequal(isnan(ref), isnan(pa.(n))), ['PiG alone: ' n]);
      ok = ~isnan(ref);
      aworst = max(aworst, max(abs(pa.(n)(ok) - ref(ok))));
    end
  end
  check(aworst < 1e-4 && ~isfield(pa, 'LHFTBA'), sprintf('PiG alone vs Vicon: %g deg', aworst));
  expect_error(@() openofm.dynamic(dy, []), 'openofm:usage', 'calib');
  printf('octave mex: Plug-in Gait alone (calib [], PiG only) vs Vicon max %g deg\n', aworst);
  % process with 'Settings': its markers: map reads the walking trial too
  % (a walk renamed by `ofm events -o --settings`): the plain walk's channels
  wr = fullfile(ref_dir, 'walk_renamed.c3d');
  if exist(wr, 'file')
    pr = openofm.process(st, wr, 'Settings', fullfile(ref_dir, 'fwd.yml'), 'PiG', 'on', ...
                         'PiGMarkerDiameter', 14);
    fn = fieldnames(pg);
    allsame = numel(fn) == numel(fieldnames(pr));
    for i = 1:numel(fn)
      allsame = allsame && isfield(pr, fn{i}) && isequaln(pr.(fn{i}), pg.(fn{i}));
    end
    check(allsame, 'process Settings: the renamed walk gives the plain walk''s channels');
    printf('octave mex: process with Settings (markers: map) on a renamed walk: %d channels as the plain walk\n', numel(fn));
  end

  % --- Plug-in Gait kinetics on a walk with two force plates, against
  % `ofm static` + `ofm dynamic --kinetics on` (its CSV: 9 significant
  % digits), validity exact; 'Kinetics', 'off' gives none
  kcsv = fullfile(ref_dir, 'kin.csv');
  nkin = 0; kworst = 0;
  if exist(kcsv, 'file')
    kt = fullfile(ref_dir, 'kin_trial.c3d');
    kcal = openofm.static(kt, 'PiG', 'only');
    kout = openofm.dynamic(kt, kcal, 'PiG', 'only', 'Kinetics', 'on');
    [hdr, cols] = read_csv(kcsv);
    kin = {'GroundReactionForce', 'NormalisedGRF', 'AnkleForce', 'KneeForce', 'HipForce', ...
           'GroundReactionMoment', 'AnkleMoment', 'KneeMoment', 'HipMoment', ...
           'AnklePower', 'KneePower', 'HipPower'};
    for s = 'LR'
      for q = 1:numel(kin)
        n = [s kin{q}];
        check(isfield(kout, n), ['dynamic Kinetics on: ' n]);
        want = zeros(size(cols, 1), 3);
        for a = 1:3
          k = find(strcmp(hdr, sprintf('%s_%c', n, 'XYZ'(a))));
          check(numel(k) == 1, ['the CLI CSV has ' n]);
          want(:, a) = cols(:, k);
        end
        got = kout.(n);
        check(isequal(size(got), size(want)), ['kinetics: size of ' n]);
        check(isequal(isnan(got), isnan(want)), ['kinetics: validity as the CLI: ' n]);
        v = ~isnan(want);
        check(any(v(:)), ['kinetics: ' n ' has valid frames']);
        err = abs(got(v) - want(v)) ./ max(abs(want(v)), 1e-30);
        kworst = max(kworst, max(err));
        nkin = nkin + 1;
      end
    end
    check(kworst <= 1e-8, sprintf('kinetics: max relative |MEX - CLI| = %g', kworst));
    koff = openofm.dynamic(kt, kcal, 'PiG', 'only', 'Kinetics', 'off');
    check(~isfield(koff, 'LAnkleMoment') && isfield(koff, 'LKneeAngles'), ...
          'dynamic Kinetics off: no kinetic channels');
    kp = openofm.process(kt, kt, 'PiG', 'only', 'Kinetics', 'on');
    check(same(kp, kout), 'process(static, walk) with kinetics == static + dynamic');
    kpo = openofm.process(kt, kt, 'PiG', 'only', 'Kinetics', 'off');
    check(~isfield(kpo, 'LAnkleMoment') && isfield(kpo, 'LKneeAngles'), ...
          'process Kinetics off: no kinetic channels');
    expect_error(@() openofm.dynamic(kt, kcal, 'PiG', 'only', 'ForcePlates', 'L=9'), ...
                 'openofm:usage', 'L=9');
  end

  bad = fullfile(tmp_dir, 'bad.c3d');
  fid = fopen(bad, 'w'); fwrite(fid, 'hello, not a C3D file'); fclose(fid);

  % --- events, against `ofm events --json` (times printed to 1e-6 s)
  jf = fullfile(ref_dir, 'events.json');
  nev = 0;
  if exist(jf, 'file')
    want = jsondecode(fileread(jf));
    [ev, einfo] = openofm.events(dy);
    nev = numel(ev.frame);
    check(nev == numel(want) && nev > 0, 'events: as many as ofm events');
    check(isequal(ev.frame(:), [want.frame]'), 'events: frames as ofm events');
    check(max(abs(ev.time(:) - [want.time]')) <= 0.5e-6, 'events: times as ofm events');
    check(isequal(ev.context(:), {want.context}') && isequal(ev.label(:), {want.label}'), ...
          'events: contexts and labels as ofm events');
    check(einfo.ndetected == nev, 'events: info.ndetected');
    expect_error(@() openofm.events(dy, 'Method', 'bogus'), 'openofm:usage', 'Method');
    expect_error(@() openofm.events(bad), 'openofm:format', 'bad.c3d');
    % 'Settings': its markers: map as `ofm events --settings` (the left heel
    % and toe read as other names: the left foot falls back to others)
    mf = fullfile(ref_dir, 'events_map.json');
    if exist(mf, 'file')
      wm = jsondecode(fileread(mf));
      evm = openofm.events(dy, 'Settings', fullfile(ref_dir, 'map.yml'));
      check(isequal(evm.frame(:), [wm.frame]') && ...
            max(abs(evm.time(:) - [wm.time]')) <= 0.5e-6, 'events Settings: as ofm events');
      check(~isequal(evm.time(:), ev.time(:)), 'events Settings: the map changed nothing');
      expect_error(@() openofm.events(dy, 'Settings', fullfile(ref_dir, 'none.yml')), ...
                   'openofm:io', 'none.yml');
      printf('octave mex: events with Settings (markers: map): %d, equal to ofm events --settings\n', ...
             numel(evm.frame));
    end
  end

  % --- cycles, against `ofm cycles` (its CSV prints 9 significant digits:
  % the curves must agree to 1e-8 relative, 1e-9 absolute near 0)
  cf = fullfile(ref_dir, 'with_events.c3d');
  ncy = 0;
  if exist(cf, 'file')
    r = openofm.cycles(cf);
    js = jsondecode(fileread(fullfile(ref_dir, 'cycles.json')));
    ncy = numel(r.cycles);
    check(ncy == numel(js.cycles) && ncy > 0, 'cycles: as many as ofm cycles');
    for i = 1:ncy
      a = r.cycles(i); b = js.cycles(i);
      check(strcmp(a.side, b.side) && a.cycle == b.cycle && a.foot_strike == b.foot_strike && ...
            a.next_foot_strike == b.next_foot_strike && a.foot_off == b.foot_off, ...
            sprintf('cycles: cycle %d events as ofm cycles', i));
      check(abs(a.foot_off_pct - b.foot_off_pct) <= 1e-6, 'cycles: foot off %');
    end
    fid = fopen(fullfile(ref_dir, 'cycles.csv'), 'r');
    t = textscan(fid, '%s %s %f %s %s %f %f', 'Delimiter', ',', 'HeaderLines', 1, ...
                 'EmptyValue', NaN);
    fclose(fid);
    worst = 0;
    comps = {'X', 'Y', 'Z'};
    for i = 1:ncy
      a = r.cycles(i);
      for c = 1:numel(r.channels)
        for k = 1:3
          rows = strcmp(t{2}, a.side) & t{3} == a.cycle & strcmp(t{4}, r.channels{c}) & ...
                 strcmp(t{5}, comps{k});
          want = t{7}(rows);
          got = a.curves.(r.channels{c})(:, k);
          check(numel(want) == r.points && isequal(isnan(want), isnan(got)), ...
                ['cycles: points of ' r.channels{c}]);
          v = ~isnan(want);
          worst = max([worst; abs(got(v) - want(v)) ./ max(abs(want(v)), 0.1)]);
        end
      end
    end
    check(worst <= 1e-8, sprintf('cycles: curves differ from ofm cycles by %g (relative)', worst));
    expect_error(@() openofm.cycles(cf, 'Points', 1), 'openofm:usage', 'Points');
    expect_error(@() openofm.cycles(bad), 'openofm:format', 'bad.c3d');
    % an unusable EVENT group (a NaN time): the documented identifier
    nf = fullfile(ref_dir, 'nan_event.c3d');
    expect_error(@() openofm.cycles(nf), 'openofm:format', 'EVENT:TIMES');
    expect_error(@() openofm.events(nf), 'openofm:format', 'EVENT:TIMES');
    % one file twice: refused, as ofm cycles refuses it
    expect_error(@() openofm.cycles({cf, cf}), 'openofm:usage', 'given twice');
  end
  % the MEX takes every method ofm events takes
  evz = openofm.events(dy, 'Method', 'zeni');
  check(numel(evz.frame) > 0 && all(strcmp(evz.source, 'kinematic') | strcmp(evz.source, 'file')), ...
        "events: 'Method', 'zeni'");
  % what the calibration fixes, as ofm dynamic: another model refused,
  % a fixed option warned about and kept
  expect_error(@() openofm.dynamic(dy, cal, 'Model', '1.1'), 'openofm:usage', 'recalibrate');
  lastwarn('');
  [outf, infof] = openofm.dynamic(dy, cal, 'HindFootFlat', 'R');
  check(~isempty(strfind(infof.warning, 'RHindFootFlat')) && ...
        ~isempty(strfind(infof.warning, 'fixed by the calibration')) && ...
        ~isempty(strfind(lastwarn(), 'RHindFootFlat')), ...
        sprintf('dynamic: HindFootFlat R with a calibration without it warns (%s)', lastwarn()));
  check(same(outf, out10), 'dynamic: the fixed option is kept as the calibration has it');
  % a NUL in a file name is no file name
  expect_error(@() openofm.read_c3d([dy char(0) 'x']), 'openofm:usage', 'NUL');
  expect_error(@() openofm.events([dy char(0) 'x']), 'openofm:usage', 'NUL');

  % --- errors: identifiers, and the session goes on
  expect_error(@() openofm.read_c3d(fullfile(tmp_dir, 'no-such.c3d')), 'openofm:io', 'no-such.c3d');
  expect_error(@() openofm.read_c3d(bad), 'openofm:format', 'bad.c3d');
  expect_error(@() openofm.static(dy), 'openofm:model', 'LMMA');
  expect_error(@() openofm.static(st, 'NoSuchOption', 1), 'openofm:usage', 'NoSuchOption');
  expect_error(@() openofm.static(st, 'Model'), 'openofm:usage', 'pairs');
  expect_error(@() openofm.static(st, 'Model', '2.0'), 'openofm:usage', '2.0');
  expect_error(@() openofm.static(st, 'HindFootFlat', 'X'), 'openofm:usage', 'HindFootFlat');
  expect_error(@() openofm.static(st, 'MarkerDiameter', -3), 'openofm:usage', 'MarkerDiameter');
  expect_error(@() openofm.static(42), 'openofm:usage', 'file name');
  expect_error(@() openofm.dynamic(dy, 42), 'openofm:usage', 'calib');
  expect_error(@() openofm.dynamic(dy, fullfile(tmp_dir, 'none.calib')), 'openofm:io', 'none.calib');
  expect_error(@() openofm.static(st, 'Settings', fullfile(tmp_dir, 'none.yml')), 'openofm:io', 'none.yml');
  expect_error(@() ofm_mex('no_such_command'), 'openofm:usage', 'no_such_command');
  expect_error(@() ofm_mex(), 'openofm:usage', '+openofm');
  check(same(openofm.process(st, dy), out10), 'after the errors the gateway still works');

  printf('octave mex: Default v1.0 max |MEX - C| = %g, v1.1 %g, with options %g (tolerance %g)\n', ...
         d10, d11, dop, tol);
  printf('octave mex: events: %d, frames equal to ofm events --json\n', nev);
  printf('octave mex: cycles: %d, events and curves equal to ofm cycles (CSV, 9 digits)\n', ncy);
  printf('octave mex: kinetics: %d channels equal to ofm dynamic --kinetics on (CSV, max relative %g)\n', ...
         nkin, kworst);
  printf('octave mex: all checks passed\n');
end

function [hdr, cols] = read_csv(f)
  % a numeric CSV with a header line; empty cells are NaN
  fid = fopen(f, 'r');
  check(fid >= 0, ['cannot read ' f]);
  hdr = strsplit(fgetl(fid), ',');
  fmt = repmat('%f', 1, numel(hdr));
  t = textscan(fid, fmt, 'Delimiter', ',', 'EmptyValue', NaN, 'CollectOutput', true);
  fclose(fid);
  cols = t{1};
end

function check(ok, what)
  if ~ok
    error('test:failed', 'FAILED: %s', what);
  end
end

function ok = same(a, b)
  ok = isequal(sort(fieldnames(a)), sort(fieldnames(b)));
  names = fieldnames(a);
  for i = 1:numel(names)
    ok = ok && isequaln(a.(names{i}), b.(names{i}));
  end
end

function worst = compare(out, ref, tol, what)
  % ref.names + ref.bin written by mex_reference (exact doubles)
  fid = fopen([ref '.names'], 'r');
  check(fid >= 0, [what ': reference ' ref '.names']);
  names = textscan(fid, '%s');
  names = names{1};
  fclose(fid);
  fid = fopen([ref '.bin'], 'r');
  check(fid >= 0, [what ': reference ' ref '.bin']);
  data = fread(fid, inf, 'double');
  fclose(fid);
  nc = numel(names);
  check(nc > 20 && mod(numel(data), 3 * nc) == 0, [what ': reference has the channels']);
  data = reshape(data, 3, [], nc);
  check(isequal(sort(fieldnames(out)), sort(names)), [what ': the same channels as the library']);
  worst = 0;
  for i = 1:nc
    want = data(:, :, i)';
    got = out.(names{i});
    check(isequal(size(got), size(want)), [what ': size of ' names{i}]);
    check(isequal(isnan(got), isnan(want)), [what ': NaN frames of ' names{i}]);
    v = ~isnan(want);
    if any(v(:))
      worst = max(worst, max(abs(got(v) - want(v))));
    end
  end
  check(worst <= tol, sprintf('%s: max |MEX - C| = %g > %g', what, worst, tol));
end

function expect_error(f, id, needle)
  try
    f();
  catch e
    check(strcmp(e.identifier, id), sprintf('error id %s, wanted %s (%s)', e.identifier, id, e.message));
    check(~isempty(strfind(e.message, needle)), sprintf('message "%s" lacks "%s"', e.message, needle));
    return;
  end
  check(false, sprintf('no error, wanted %s', id));
end
