function [out, info] = process(static_file, dynamic_file, varargin)
%OPENOFM.PROCESS  Calibrate on a static trial and process a walking trial.
%   [out, info] = openofm.process(static_file, dynamic_file, Name, Value, ...)
%   as `ofm process --static S --dynamic D`: openofm.static with the options,
%   then openofm.dynamic with that calibration. Options, out and info as
%   there, e.g.
%     out = openofm.process('static.c3d', 'walk01.c3d', 'Model', '1.1');
%     plot(out.RFFHFA(:, 1))
  [out, info] = ofm_mex('process', static_file, dynamic_file, varargin{:});
  if ~isempty(info.warning)
    warning('openofm:skipped', '%s: %s', dynamic_file, info.warning);
  end
end
