function c = read_c3d(file)
%OPENOFM.READ_C3D  Read a C3D file.
%   c = openofm.read_c3d(file) returns a struct:
%     markers        struct, one field per point label (made a valid MATLAB
%                    name), frames x 3 double in the file's units, NaN where
%                    the sample is invalid
%     labels, descriptions   1 x points cell of the labels as in the file
%     points         frames x 3 x points double (NaN invalid)
%     residuals      frames x points double (negative = invalid)
%     rate, first_frame      point rate (Hz), first frame (1-based)
%     analog         samples x channels double (scaled), analog_labels, analog_rate
%     parameters     struct: parameters.GROUP.NAME (text as char or cell,
%                    numbers as double arrays of the parameter's dimensions)
%   Errors are raised with the identifiers openofm:io, openofm:format,
%   openofm:usage, openofm:nomem.
  c = ofm_mex('read_c3d', file);
  c.markers = struct();
  names = matlab.lang.makeUniqueStrings(matlab.lang.makeValidName(c.labels));
  for i = 1:numel(names)
    c.markers.(names{i}) = c.points(:, :, i);
  end
  p = c.parameters;
  c.parameters = struct();
  for i = 1:size(p, 1)
    g = matlab.lang.makeValidName(p{i, 1});
    n = matlab.lang.makeValidName(p{i, 2});
    if ~isfield(c.parameters, g)
      c.parameters.(g) = struct();
    end
    c.parameters.(g).(n) = p{i, 3};
  end
end
