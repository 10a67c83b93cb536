function build_mex(outdir)
%BUILD_MEX  Compile the openofm MEX gateway with MATLAB's mex (or Octave's).
%   In MATLAB, from any folder:
%     run('/path/to/openofm/matlab/build_mex.m')      % or: cd matlab; build_mex
%   compiles matlab/ofm_mex.c together with the library sources of src/
%   (every .c except the command line in src/cli/; in src/platform/ the
%   files for this operating system) into matlab/ofm_mex.<mexext>, so
%     addpath('/path/to/openofm/matlab')
%   is all a session needs afterwards. build_mex(outdir) puts the MEX file
%   in outdir instead. Needs a C compiler MATLAB supports (`mex -setup C`):
%   gcc on Linux, MinGW-w64 or Visual Studio on Windows, Xcode on macOS.
%   Octave users need not run it: CMake builds build/matlab/ofm_mex.mex
%   with mkoctfile (`cmake --build build`), but it works there too.
  here = fileparts(mfilename('fullpath'));
  root = fileparts(here);
  if nargin < 1
    outdir = here;
  end
  version = project_version(fullfile(root, 'CMakeLists.txt'));
  % Each library source is compiled through a one-line wrapper defining
  % OFM_VERSION_STRING, as CMake does: a quoted -D value does not survive
  % every mex/shell/compiler combination.
  gen = tempname();
  mkdir(gen);
  cleanup = onCleanup(@() rmdir(gen, 's'));
  src = wrap_sources(library_sources(fullfile(root, 'src')), gen, version);
  args = {['-I' fullfile(root, 'include')], ['-I' fullfile(root, 'src')], ...
          ['-DOFM_MEX_VERSION=' version]};
  if ispc
    args{end + 1} = '-lshell32';   % the platform module (src/platform/platform_win.c)
  else
    args = [args, {'-D_POSIX_C_SOURCE=200809L', '-lpthread', '-lm'}];
  end
  if exist('OCTAVE_VERSION', 'builtin')
    % Octave's mex is mkoctfile --mex: -o names the output file
    setenv('CFLAGS', '-O2 -std=c11');
    args = [args, {'-o', fullfile(outdir, 'ofm_mex.mex')}];
  else
    if ~ispc
      args{end + 1} = 'CFLAGS=$CFLAGS -std=c11';
    end
    args = [args, {'-outdir', outdir, '-output', 'ofm_mex'}];
  end
  mex(args{:}, fullfile(here, 'ofm_mex.c'), src{:});
  fprintf('build_mex: built ofm_mex in %s; addpath(''%s'') to use +openofm\n', outdir, here);
end

function out = wrap_sources(files, gen, version)
  out = cell(size(files));
  for i = 1:numel(files)
    [d, name] = fileparts(files{i});
    [~, folder] = fileparts(d);
    out{i} = fullfile(gen, ['ofm_' folder '_' name '.c']);
    fid = fopen(out{i}, 'w');
    if fid < 0
      error('openofm:io', 'build_mex: cannot write %s', out{i});
    end
    fprintf(fid, '#define OFM_VERSION_STRING "%s"\n#include "%s"\n', version, ...
            strrep(files{i}, '\', '/'));
    fclose(fid);
  end
end

function v = project_version(cmakelists)
  t = fileread(cmakelists);
  tok = regexp(t, 'project\(\s*openofm\s+VERSION\s+([0-9.]+)', 'tokens', 'once');
  if isempty(tok)
    error('openofm:usage', 'build_mex: no project(openofm VERSION ...) in %s', cmakelists);
  end
  v = tok{1};
end

function files = library_sources(src)
  files = {};
  d = dir(src);
  for i = 1:numel(d)
    name = d(i).name;
    if ~d(i).isdir || name(1) == '.' || strcmp(name, 'cli')
      continue;
    end
    c = dir(fullfile(src, name, '*.c'));
    for j = 1:numel(c)
      f = lower(c(j).name);
      if strcmp(name, 'platform') && ((~isempty(strfind(f, 'win')) && ~ispc) || ...
                                      (~isempty(strfind(f, 'posix')) && ispc))
        continue;   % the other operating system's implementation
      end
      files{end + 1} = fullfile(src, name, c(j).name); %#ok<AGROW>
    end
  end
  if isempty(files)
    error('openofm:usage', 'build_mex: no library sources under %s', src);
  end
end
